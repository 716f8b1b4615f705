#include "render/canvas.h"

#include <cairo-svg.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "render/render.h"

namespace swarmgrid {

namespace {

cairo_status_t write_to_file(void* file, const unsigned char* data, unsigned int length) {
  return std::fwrite(data, 1, length, static_cast<std::FILE*>(file)) == length
             ? CAIRO_STATUS_SUCCESS
             : CAIRO_STATUS_WRITE_ERROR;
}

// The file, opened for writing after its folder is made; throws with the OS's reason.
std::FILE* open_output(const std::string& path) {
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  std::error_code ec;
  if (!parent.empty()) std::filesystem::create_directories(parent, ec);
  if (ec) {
    throw std::invalid_argument("cannot write " + path + ": cannot create the folder " +
                                parent.string() + ": " + ec.message() + ".");
  }
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (file == nullptr) {
    throw std::invalid_argument("cannot write " + path + ": " + std::strerror(errno) + ".");
  }
  return file;
}

}  // namespace

Canvas::Canvas(const std::string& path, int width, int height) : path_(path) {
  const std::string ext = file_extension(path);
  if (ext != ".svg" && ext != ".png") {
    throw std::invalid_argument("cannot write " + path +
                                ": the file name must end in .png or .svg.");
  }
  file_ = open_output(path);
  if (ext == ".svg") {
    svg_ = true;
    surface_ = cairo_svg_surface_create_for_stream(write_to_file, file_, width, height);
  } else {
    surface_ = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, width, height);
  }
  if (cairo_surface_status(surface_) != CAIRO_STATUS_SUCCESS) {
    const std::string why = cairo_status_to_string(cairo_surface_status(surface_));
    cairo_surface_destroy(surface_);
    std::fclose(file_);
    throw std::invalid_argument("cannot write " + path + ": " + why + ".");
  }
  cr_ = cairo_create(surface_);
  cairo_set_source_rgb(cr_, 1, 1, 1);
  cairo_paint(cr_);
  cairo_select_font_face(cr_, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
}

Canvas::~Canvas() {
  if (cr_ != nullptr) cairo_destroy(cr_);
  if (surface_ != nullptr) cairo_surface_destroy(surface_);
  if (file_ != nullptr) {
    // finish() was never reached: a half-drawn figure is not left behind.
    std::fclose(file_);
    std::remove(path_.c_str());
  }
}

void Canvas::finish() {
  cairo_destroy(cr_);
  cr_ = nullptr;
  cairo_status_t status = CAIRO_STATUS_SUCCESS;
  if (svg_) {
    cairo_surface_finish(surface_);
    status = cairo_surface_status(surface_);
  } else {
    cairo_surface_flush(surface_);
    status = cairo_surface_write_to_png_stream(surface_, write_to_file, file_);
  }
  const bool closed = std::fclose(file_) == 0;
  file_ = nullptr;
  if (status == CAIRO_STATUS_WRITE_ERROR || !closed) {
    throw std::invalid_argument("cannot write " + path_ + ": " + std::strerror(errno) + ".");
  }
  if (status != CAIRO_STATUS_SUCCESS) {
    throw std::invalid_argument("cannot write " + path_ + ": " + cairo_status_to_string(status) +
                                ".");
  }
}

void text_at(cairo_t* cr, const std::string& s, double x, double y, double ax, double ay,
             double size) {
  cairo_set_font_size(cr, size);
  cairo_text_extents_t e;
  cairo_text_extents(cr, s.c_str(), &e);
  cairo_move_to(cr, x - e.width * ax - e.x_bearing, y - e.height * ay - e.y_bearing);
  cairo_show_text(cr, s.c_str());
}

void rotated_text(cairo_t* cr, const std::string& s, double x, double y, double angle,
                  double size) {
  cairo_save(cr);
  cairo_translate(cr, x, y);
  cairo_rotate(cr, angle);
  text_at(cr, s, 0, 0, 0.5, 0.5, size);
  cairo_restore(cr);
}

std::vector<double> nice_ticks(double lo, double hi, int target) {
  std::vector<double> out;
  if (!(hi > lo)) return {lo};
  const double raw = (hi - lo) / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0}) {
    step = m * mag;
    if (step >= raw) break;
  }
  for (double v = std::ceil(lo / step) * step; v <= hi + step * 1e-9; v += step) {
    out.push_back(std::abs(v) < step * 1e-9 ? 0.0 : v);
  }
  return out;
}

std::string tick_label(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

}  // namespace swarmgrid
