#include "core/io/unit_guess.hpp"

#include <cstdio>

namespace ss {

std::string guess_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

void guess_units_from_diagonal(double diagonal, ImportGuess& g) {
  const std::string why = " (bounding-box diagonal " + guess_number(diagonal);
  if (diagonal > 300) {
    g.scale = 0.001f;
    g.units_note = "units: millimetres" + why + " > 300), scaled by 0.001";
  } else if (diagonal > 3) {
    g.scale = 0.01f;
    g.units_note = "units: centimetres" + why + " > 3), scaled by 0.01";
  } else {
    g.scale = 1.0f;
    g.units_note = "units: metres" + why + " <= 3)";
  }
}

void finish_guess_note(ImportGuess& g) {
  std::string guessed = g.units_note;
  if (!g.up_note.empty()) guessed += (guessed.empty() ? "" : "; ") + g.up_note;
  g.note = guessed.empty() ? "" : "guessed " + guessed + " (set --scale / --up to override)";
}

}  // namespace ss
