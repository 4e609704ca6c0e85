#include "core/io/jpeg_image.hpp"

#include "core/io/file_error.hpp"
#include "core/io/text_words.hpp"

// jpeglib.h needs size_t and FILE declared first.
#include <jpeglib.h>
#include <cstddef>
#include <cstdio>

#include <csetjmp>
#include <string>
#include <vector>

namespace ss {

namespace fs = std::filesystem;

// libjpeg reports errors through error_exit, which must not return: it longjmps back into the
// phase function that called libjpeg. Those frames hold only trivially destructible locals, so
// the jump skips no destructor; buffers belong to the caller, outside any setjmp.

namespace {

struct JpegError {
  jpeg_error_mgr mgr;
  std::jmp_buf jump;
  char message[JMSG_LENGTH_MAX] = {};
  bool corrupt_warning = false;
};

void on_error_exit(j_common_ptr info) {
  auto* e = reinterpret_cast<JpegError*>(info->err);
  (*info->err->format_message)(info, e->message);
  std::longjmp(e->jump, 1);
}

// Level -1 is a warning: libjpeg found corrupt data and patched it up. The first one is kept.
void on_emit_message(j_common_ptr info, int level) {
  auto* e = reinterpret_cast<JpegError*>(info->err);
  if (level >= 0 || e->corrupt_warning) return;
  e->corrupt_warning = true;
  (*info->err->format_message)(info, e->message);
}

struct JpegHeader {
  int width = 0, height = 0, channels = 0;
  bool cmyk = false;
};

bool read_header_phase(jpeg_decompress_struct* c, JpegError* e, const std::uint8_t* data,
                       std::size_t size, JpegHeader* h) {
  if (setjmp(e->jump)) return false;
  jpeg_create_decompress(c);
  c->mem->max_memory_to_use = 512L << 20;
  jpeg_mem_src(c, data, static_cast<unsigned long>(size));
  jpeg_read_header(c, TRUE);
  h->cmyk = c->jpeg_color_space == JCS_CMYK || c->jpeg_color_space == JCS_YCCK;
  if (c->num_components == 1) {
    c->out_color_space = JCS_GRAYSCALE;
  } else if (h->cmyk) {
    c->out_color_space = JCS_CMYK;
  } else {
    c->out_color_space = JCS_EXT_BGR;
  }
  h->width = static_cast<int>(c->image_width);
  h->height = static_cast<int>(c->image_height);
  return true;
}

// Separate from the header, because libjpeg allocates for the whole image here (a progressive
// file's coefficients), after the size has been checked against the file's.
bool start_phase(jpeg_decompress_struct* c, JpegError* e, JpegHeader* h) {
  if (setjmp(e->jump)) return false;
  jpeg_start_decompress(c);
  h->width = static_cast<int>(c->output_width);
  h->height = static_cast<int>(c->output_height);
  h->channels = c->output_components;
  return true;
}

bool read_rows_phase(jpeg_decompress_struct* c, JpegError* e, std::uint8_t* const* rows) {
  if (setjmp(e->jump)) return false;
  while (c->output_scanline < c->output_height) {
    JSAMPROW row = rows[c->output_scanline];
    jpeg_read_scanlines(c, &row, 1);
  }
  jpeg_finish_decompress(c);
  return true;
}

// Adobe CMYK JPEGs store inverted inks; this is OpenCV's conversion, so photos read as before.
void cmyk_to_bgr(const std::uint8_t* cmyk, std::uint8_t* bgr, std::size_t pixels) {
  for (std::size_t i = 0; i < pixels; ++i, cmyk += 4, bgr += 3) {
    const int c = cmyk[0], m = cmyk[1], y = cmyk[2], k = cmyk[3];
    bgr[0] = static_cast<std::uint8_t>(k - ((255 - y) * k >> 8));
    bgr[1] = static_cast<std::uint8_t>(k - ((255 - m) * k >> 8));
    bgr[2] = static_cast<std::uint8_t>(k - ((255 - c) * k >> 8));
  }
}

std::string jpeg_problem(const JpegError& e, bool warning) {
  return std::string(warning ? "the JPEG data is damaged" : "cannot decode the JPEG") +
         " (libjpeg: " + one_line(e.message, 80) + ")";
}

}  // namespace

void decode_jpeg(std::span<const std::uint8_t> bytes, const fs::path& name,
                 const std::function<std::uint8_t*(const PngLayout&)>& allocate) {
  jpeg_decompress_struct c = {};
  JpegError e;
  c.err = jpeg_std_error(&e.mgr);
  e.mgr.error_exit = on_error_exit;
  e.mgr.emit_message = on_emit_message;
  struct Guard {
    jpeg_decompress_struct* c;
    ~Guard() { jpeg_destroy_decompress(c); }
  } guard{&c};
  const auto offset = [&] {
    return bytes.size() - (c.src ? static_cast<std::size_t>(c.src->bytes_in_buffer) : 0);
  };

  JpegHeader h;
  if (!read_header_phase(&c, &e, bytes.data(), bytes.size(), &h))
    throw FileError::at_offset(name, offset(), jpeg_problem(e, false));
  // Every 8x8 block of the first component takes at least one bit, so a file holds at most
  // 512 pixels per byte: a size beyond that is refused before anything is allocated for it.
  const std::uint64_t pixels = static_cast<std::uint64_t>(h.width) * h.height;
  if (pixels > 600 * static_cast<std::uint64_t>(bytes.size()) + 65536)
    throw FileError(name, "claims " + std::to_string(h.width) + "x" + std::to_string(h.height) +
                              " pixels, more than " + std::to_string(bytes.size()) +
                              " bytes can hold (truncated or malformed)");
  if (!start_phase(&c, &e, &h)) throw FileError::at_offset(name, offset(), jpeg_problem(e, false));
  PngLayout layout{h.width, h.height, h.cmyk ? 3 : h.channels, 1};
  std::uint8_t* base = allocate(layout);
  std::vector<std::uint8_t> cmyk(h.cmyk ? static_cast<std::size_t>(h.width) * h.height * 4 : 0);
  std::vector<std::uint8_t*> rows(static_cast<std::size_t>(h.height));
  const std::size_t row_bytes = static_cast<std::size_t>(h.width) * h.channels;
  for (std::size_t y = 0; y < rows.size(); ++y)
    rows[y] = (h.cmyk ? cmyk.data() : base) + y * row_bytes;
  if (!read_rows_phase(&c, &e, rows.data()))
    throw FileError::at_offset(name, offset(), jpeg_problem(e, false));
  if (e.corrupt_warning) throw FileError::at_offset(name, offset(), jpeg_problem(e, true));
  if (h.cmyk) cmyk_to_bgr(cmyk.data(), base, static_cast<std::size_t>(h.width) * h.height);
}

}  // namespace ss
