#pragma once
// Drawing the workbench's figures with QCustomPlot, on screen and to files. The one place that
// turns a workbench::Figure into pixels: the window's plot panels and `decotune plot` both call
// it, so the files show what the window shows. No Qt type in this header but a forward
// declaration, so code that only saves figures does not compile Qt's headers.
#include <filesystem>
#include <string_view>

#include "decotune/workbench/workbench.hpp"

class QCustomPlot;

namespace decotune::qt {

/// Replaces what `plot` shows by `figure`: one graph per curve (compared curves dashed, a
/// colour per label shared by a curve and its compared twin), axis labels, log axes with
/// decade ticks, the legend, ranges fitted to the data; then replots.
void draw_figure(QCustomPlot& plot, const workbench::Figure& figure);

enum class ImageFormat { kPng, kPdf };

/// Renders `figure` at width x height pixels (PNG) or points (PDF) into `path`, atomically (a
/// temporary file beside it, then a rename). Needs a QApplication. Throws std::runtime_error
/// naming the path when it cannot be written.
void save_figure(const workbench::Figure& figure, const std::filesystem::path& path,
                 ImageFormat format, int width = 1000, int height = 600);

/// Selects the offscreen platform (QT_QPA_PLATFORM=offscreen) when neither DISPLAY nor
/// WAYLAND_DISPLAY is set and QT_QPA_PLATFORM is not set already. Call before the QApplication.
void choose_platform();

}  // namespace decotune::qt
