#pragma once
// The report's HTML: escaped text, figures, tables and the run tables read from the store. One
// self-contained page: inline CSS, one small inline script that marks <body data-images="loaded">
// once every image has decoded (for the headless-browser test), no external resource.
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "store/store.h"

namespace rovernav::pipeline {

std::string HtmlEscape(const std::string& text);
// v with `decimals` digits after the point; "-" when it is not finite.
std::string Fixed(double v, int decimals);

struct HtmlTable {
  std::string caption;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};

class Html {
 public:
  void Header(const std::string& title, const std::vector<std::pair<std::string, std::string>>& summary);
  void Callout(const std::string& kind, const std::string& text);  // kind: ok, warn, none
  void Heading(const std::string& title);
  // alt: what the figure shows in words (its legend), for readers who cannot see it.
  void Figure(const std::string& title, const std::string& file, int width_px, int height_px, const std::string& caption,
              const std::string& alt);
  void Absent(const std::string& title, const std::string& sentence);
  void Table(const std::string& title, const HtmlTable& table);
  void Footer(const std::string& text);
  std::string str() const { return out_.str(); }

 private:
  std::ostringstream out_;
};

// Tables of the traverse's runs with what the store records of their configuration: VO, mapping,
// hazard, ROI models, localization and replay.
void RunTablesOf(store::Store& store, const store::TraverseRecord& traverse, Html& html);

}  // namespace rovernav::pipeline
