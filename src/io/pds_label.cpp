#include "io/pds_label.h"

#include <cctype>
#include <charconv>
#include <cstdlib>

#include "core/error.h"

namespace rovernav::io {
namespace {

std::string Upper(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return out;
}

class OdlParser {
 public:
  OdlParser(std::string_view text, const std::string& source) : text_(text), source_(source) {}

  OdlLabel Parse() {
    OdlLabel label;
    std::vector<OdlBlock*> open{&label.root};
    while (true) {
      SkipBlank();
      if (AtEnd()) Fail("no END statement");
      const std::string keyword = Upper(ReadKeyword());
      if (keyword.empty()) Fail(std::string("expected a keyword, found '") + Printable(text_[pos_]) + "'");
      if (keyword == "END") {
        while (!AtEnd() && text_[pos_] != '\n') ++pos_;
        label.end_offset_bytes = AtEnd() ? pos_ : pos_ + 1;
        if (open.size() != 1) Fail(open.back()->kind + " " + open.back()->name + " is not closed before END");
        return label;
      }
      const bool closes = keyword == "END_GROUP" || keyword == "END_OBJECT";
      SkipBlank();
      if (closes) {
        if (open.size() == 1) Fail(keyword + " without an open block");
        if (Peek() == '=') {
          ++pos_;
          SkipBlank();
          const std::string name = Upper(ReadBare());
          if (name != open.back()->name) Fail(keyword + " = " + name + " closes " + open.back()->name);
        }
        if (keyword.substr(4) != open.back()->kind) Fail(keyword + " closes an " + open.back()->kind);
        open.pop_back();
        continue;
      }
      if (Peek() != '=') Fail("expected '=' after " + keyword);
      ++pos_;
      SkipBlank();
      if (keyword == "GROUP" || keyword == "OBJECT") {
        OdlBlock block;
        block.kind = keyword;
        block.name = Upper(ReadBare());
        if (block.name.empty()) Fail(keyword + " without a name");
        open.back()->blocks.push_back(std::move(block));
        open.push_back(&open.back()->blocks.back());
        continue;
      }
      open.back()->keywords.emplace_back(keyword, ReadValue());
    }
  }

 private:
  [[noreturn]] void Fail(const std::string& problem) const {
    int line = 1;
    for (std::size_t i = 0; i < pos_ && i < text_.size(); ++i) line += text_[i] == '\n';
    throw InputError(source_ + ": label does not parse: line " + std::to_string(line) + ": " + problem);
  }

  static std::string Printable(char c) {
    if (std::isprint(static_cast<unsigned char>(c))) return std::string(1, c);
    char hex[8];
    std::snprintf(hex, sizeof hex, "\\x%02x", static_cast<unsigned char>(c));
    return hex;
  }

  bool AtEnd() const { return pos_ >= text_.size(); }
  char Peek() const { return AtEnd() ? '\0' : text_[pos_]; }

  // Spaces, line ends and /* comments */.
  void SkipBlank() {
    while (!AtEnd()) {
      const char c = text_[pos_];
      if (c == ' ' || c == '\t' || c == '\r' || c == '\n') {
        ++pos_;
      } else if (c == '/' && pos_ + 1 < text_.size() && text_[pos_ + 1] == '*') {
        const std::size_t close = text_.find("*/", pos_ + 2);
        if (close == std::string_view::npos) Fail("comment is not closed");
        pos_ = close + 2;
      } else {
        return;
      }
    }
  }

  std::string ReadKeyword() {
    const std::size_t start = pos_;
    while (!AtEnd()) {
      const char c = text_[pos_];
      if (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == ':' || c == '^') {
        ++pos_;
      } else {
        break;
      }
    }
    return std::string(text_.substr(start, pos_ - start));
  }

  // An unquoted token: a number, a symbol, a date, a based integer `2#0101#`.
  std::string ReadBare() {
    const std::size_t start = pos_;
    while (!AtEnd()) {
      const char c = text_[pos_];
      if (c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == ',' || c == ')' || c == '}' || c == '(' ||
          c == '{' || c == '<' || c == '=' || c == '"') {
        break;
      }
      if (!std::isprint(static_cast<unsigned char>(c))) Fail("unexpected byte " + Printable(c));
      ++pos_;
    }
    return std::string(text_.substr(start, pos_ - start));
  }

  // Labels nest sequences two deep ((a, b), (c, d)); the bound keeps a malformed label from
  // overflowing the stack (libFuzzer found 9,598 nested brackets) instead of being refused.
  static constexpr int kMaxSequenceDepth = 32;

  OdlValue ReadValue(int depth = 0) {
    SkipBlank();
    OdlValue value;
    const char c = Peek();
    if (c == '(' || c == '{') {
      if (depth >= kMaxSequenceDepth) Fail("sequences nested deeper than " + std::to_string(kMaxSequenceDepth));
      const char close = c == '(' ? ')' : '}';
      ++pos_;
      value.is_sequence = true;
      SkipBlank();
      if (Peek() == close) {
        ++pos_;
        return value;
      }
      while (true) {
        value.items.push_back(ReadValue(depth + 1));
        SkipBlank();
        if (Peek() == ',') {
          ++pos_;
          continue;
        }
        if (Peek() == close) {
          ++pos_;
          break;
        }
        Fail(std::string("expected ',' or '") + close + "' in a sequence");
      }
    } else if (c == '"' || c == '\'') {
      ++pos_;
      const std::size_t close = text_.find(c, pos_);
      if (close == std::string_view::npos) Fail("quoted string is not closed");
      value.text = std::string(text_.substr(pos_, close - pos_));
      value.quoted = true;
      pos_ = close + 1;
    } else {
      value.text = ReadBare();
      if (value.text.empty()) Fail(std::string("expected a value, found '") + Printable(c) + "'");
    }
    // A unit may follow on the same line: `409.6 <ms>`.
    std::size_t look = pos_;
    while (look < text_.size() && (text_[look] == ' ' || text_[look] == '\t')) ++look;
    if (look < text_.size() && text_[look] == '<') {
      const std::size_t close = text_.find('>', look);
      if (close == std::string_view::npos) Fail("unit is not closed");
      value.unit = std::string(text_.substr(look + 1, close - look - 1));
      pos_ = close + 1;
    }
    return value;
  }

  std::string_view text_;
  const std::string& source_;
  std::size_t pos_ = 0;
};

}  // namespace

double OdlValue::Number(const std::string& what) const {
  if (is_sequence) {
    if (items.size() == 1) return items.front().Number(what);
    throw InputError(what + ": expected a number, found a sequence of " + std::to_string(items.size()));
  }
  // A based integer: radix#digits#.
  if (const std::size_t hash = text.find('#'); hash != std::string::npos && hash > 0 && text.back() == '#') {
    const int radix = std::atoi(text.substr(0, hash).c_str());
    long long parsed = 0;
    const std::string digits = text.substr(hash + 1, text.size() - hash - 2);
    const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), parsed, radix);
    if (ec != std::errc() || end != digits.data() + digits.size() || digits.empty()) {
      throw InputError(what + ": '" + text + "' is not a based integer");
    }
    return static_cast<double>(parsed);
  }
  double parsed = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), parsed);
  if (ec != std::errc() || end != text.data() + text.size() || text.empty()) {
    throw InputError(what + ": '" + text + "' is not a number");
  }
  return parsed;
}

std::vector<double> OdlValue::Numbers(const std::string& what) const {
  if (!is_sequence) return {Number(what)};
  std::vector<double> out;
  out.reserve(items.size());
  for (const OdlValue& item : items) out.push_back(item.Number(what));
  return out;
}

const OdlValue* OdlBlock::Find(std::string_view keyword) const {
  for (const auto& [name, value] : keywords) {
    if (name == keyword) return &value;
  }
  return nullptr;
}

const OdlBlock* OdlBlock::FindBlock(std::string_view block_name) const {
  for (const OdlBlock& block : blocks) {
    if (block.name == block_name) return &block;
  }
  return nullptr;
}

OdlLabel ParseOdl(std::string_view text, const std::string& source) { return OdlParser(text, source).Parse(); }

}  // namespace rovernav::io
