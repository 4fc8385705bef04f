#pragma once
// Figures for every picture rovernav writes (issues 25, 30): a Figure of one or more Axes, drawn by
// Cairo onto a PNG or an SVG surface from the same code, so that a figure in the report and the
// PNG a command writes look alike. Every Axes has a title and axis labels with units; its legend
// lists only the series that drew something; map axes (equal aspect) carry a scale bar.
//
//   plot::Figure figure(1100, 700);
//   plot::Axes& ax = figure.AddAxes();
//   ax.SetTitle("Trajectory").SetXLabel("east (m)").SetYLabel("north (m)").SetMap();
//   ax.Line(x, y, {.colour = plot::kBlue}, "visual odometry");
//   figure.Save("vo.png");  // .png or .svg
#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace rovernav::plot {

struct Colour {
  double r = 0, g = 0, b = 0, a = 1;  // 0..1
};
Colour Rgb(int r, int g, int b, double a = 1.0);

// Okabe and Ito's colour-blind safe palette.
inline const Colour kBlack{0, 0, 0};
inline const Colour kOrange{0.902, 0.624, 0.0};
inline const Colour kSkyBlue{0.337, 0.706, 0.914};
inline const Colour kGreen{0.0, 0.620, 0.451};
inline const Colour kYellow{0.941, 0.894, 0.259};
inline const Colour kBlue{0.0, 0.447, 0.698};
inline const Colour kVermillion{0.835, 0.369, 0.0};
inline const Colour kPurple{0.800, 0.475, 0.655};
inline const Colour kGrey{0.6, 0.6, 0.6};
inline const Colour kWhite{1, 1, 1};

enum class Marker { kNone, kCircle, kSquare, kTriangle, kCross };

struct Style {
  Colour colour = kBlack;
  double width_px = 2.0;           // line width, or marker outline width
  std::vector<double> dash_px{};   // empty: solid
  Marker marker = Marker::kNone;   // for Points (kNone draws circles)
  double marker_px = 7.0;          // marker diameter
  bool filled = true;              // markers and bars
  bool halo = false;               // a white outline under the line (readable over imagery)
};

// An RGB raster drawn under the series over [x_min, x_max] x [y_min, y_max] in data units;
// row 0 is the top (y_max).
struct Raster {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb{};  // width * height * 3, row-major
  double x_min = 0, x_max = 1, y_min = 0, y_max = 1;
  bool smooth = true;             // bilinear when scaled; false: nearest (categorical maps)
};

// Ticks at 1, 2, 2.5 or 5 times a power of ten inside [lo, hi], at most about max_ticks of them.
std::vector<double> NiceTicks(double lo, double hi, int max_ticks);
// Decades (and 2 and 5 times them when the range spans at most three decades) inside [lo, hi], lo > 0.
std::vector<double> LogTicks(double lo, double hi);
// A tick label with as many decimals as the tick step needs.
std::string TickLabel(double value, double step);
// The longest 1, 2 or 5 times a power of ten not above max_length (> 0).
double NiceLength(double max_length);
// "2 m", "50 cm", "1 km".
std::string LengthLabel(double metres);

class Axes {
 public:
  Axes& SetTitle(std::string title);
  Axes& SetXLabel(std::string label);  // with the unit, e.g. "distance travelled (m)"
  Axes& SetYLabel(std::string label);
  Axes& SetXLimits(double lo, double hi);
  Axes& SetYLimits(double lo, double hi);
  Axes& SetLogY(bool log = true);
  // Equal aspect in metres with a scale bar (x east, y north).
  Axes& SetMap(bool map = true);
  // Equal aspect with y growing downwards (image columns and rows), no scale bar.
  Axes& SetImageAxes(bool image = true);
  // A scale bar on equal-aspect axes whose data unit is this many metres (an image's pixel scale).
  Axes& SetScaleBar(double metres_per_unit);
  // A line under the legend, e.g. "ellipses: 3 sigma, x10".
  Axes& SetNote(std::string note);
  // A sentence drawn in the middle when the axes have nothing to show.
  Axes& SetEmptyMessage(std::string message);

  // Series: an empty label keeps it out of the legend; a series that draws nothing never shows there.
  Axes& Line(const std::vector<double>& x, const std::vector<double>& y, const Style& style, std::string label = "");
  Axes& Points(const std::vector<double>& x, const std::vector<double>& y, const Style& style, std::string label = "");
  // k-sigma ellipses of 2x2 covariances (data units squared) around the centres.
  Axes& Ellipses(const std::vector<Eigen::Vector2d>& centres, const std::vector<Eigen::Matrix2d>& covariances,
                 double k_sigma, const Style& style, std::string label = "");
  // Bars from bottom[i] (or the axis floor when bottom is empty) to top[i], centred at x[i].
  Axes& Bars(const std::vector<double>& x, const std::vector<double>& top, const std::vector<double>& bottom,
             double width, const Style& style, std::string label = "");
  Axes& Image(Raster raster);
  // A legend entry for a colour in an image (a class of a categorical map); shown only when there is an image.
  Axes& LegendPatch(const Colour& colour, std::string label);

  // What the legend will list, in order (for tests and for the report's alt text).
  std::vector<std::string> LegendLabels() const;
  bool IsMap() const { return map_; }
  bool IsEqualAspect() const { return map_ || image_axes_; }

 private:
  friend class AxesPainter;
  enum class Kind { kLine, kPoints, kEllipses, kBars, kPatch };
  struct Series {
    Kind kind = Kind::kLine;
    std::vector<double> x{}, y{}, bottom{};
    std::vector<Eigen::Vector2d> centres{};
    std::vector<Eigen::Matrix2d> covariances{};
    double k_sigma = 1, bar_width = 1;
    Style style{};
    std::string label{};
    bool Draws() const;
  };
  struct Limits {
    double x0, x1, y0, y1;
  };
  Limits DataLimits() const;
  bool HasData() const;

  std::string title_, x_label_, y_label_, note_, empty_message_;
  std::optional<std::pair<double, double>> x_limits_, y_limits_;
  bool log_y_ = false, map_ = false, image_axes_ = false;
  double scale_bar_m_per_unit_ = 0;  // 0: none (a map has 1)
  std::vector<Series> series_;
  std::vector<Raster> images_;
};

class Figure {
 public:
  // The canvas in pixels; axes are laid out on a grid of rows x cols cells.
  Figure(int width_px, int height_px, int rows = 1, int cols = 1);
  // The next cell, row by row.
  Axes& AddAxes();
  // A title over all axes (multi-panel figures).
  Figure& SetTitle(std::string title);
  // .png or .svg by the path's extension; InputError naming the path when it cannot be written.
  void Save(const std::string& path) const;
  void SavePng(const std::string& path) const;
  void SaveSvg(const std::string& path) const;
  int width_px() const { return width_; }
  int axes_count() const { return static_cast<int>(axes_.size()); }
  const Axes& axes(int i) const { return axes_.at(static_cast<std::size_t>(i)); }
  int height_px() const { return height_; }

 private:
  void Draw(void* cairo) const;
  int width_, height_, rows_, cols_;
  std::string title_;
  std::vector<Axes> axes_;
};

}  // namespace rovernav::plot
