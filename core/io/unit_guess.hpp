#pragma once
// How an imported file is converted to the studio's metres and y up, and why: the scale and up
// axis applied and a one-line account of each guess, shared by meshes and strands.
#include <string>

namespace ss {

struct ImportGuess {
  float scale = 1.0f;               // file units to metres
  char up = 'y';                    // the file's up axis, 'y' or 'z'
  std::string units_note, up_note;  // "units: millimetres (...)", empty when given, not guessed
  std::string note;                 // both guesses in one line, empty when nothing was guessed
};

// Units from the bounding-box diagonal in file units: > 300 millimetres (scale 0.001), > 3
// centimetres (0.01), else metres. Sets guess.scale and guess.units_note.
void guess_units_from_diagonal(double diagonal, ImportGuess& guess);

// Fills guess.note from the two notes ("guessed A; B (set --scale / --up to override)").
void finish_guess_note(ImportGuess& guess);

// A number as the notes print it (three significant digits).
std::string guess_number(double value);

}  // namespace ss
