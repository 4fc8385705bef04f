#include "io/vicar_label.h"

#include <cctype>
#include <charconv>
#include <cstring>
#include <limits>

#include "core/error.h"

namespace rovernav::io {
namespace {

constexpr std::string_view kLblsize = "LBLSIZE=";

std::int64_t ToInt(const std::string& text, const std::string& key, const std::string& source) {
  std::int64_t value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size() || text.empty()) {
    throw InputError(source + ": VICAR label does not parse: " + key + "='" + text + "' is not an integer");
  }
  return value;
}

}  // namespace

std::string VicarLabel::Find(const std::string& key) const {
  for (const VicarItem& item : items) {
    if (item.key == key) return item.value;
  }
  return {};
}

bool LooksLikeVicar(std::span<const std::uint8_t> bytes) {
  return bytes.size() >= kLblsize.size() && std::memcmp(bytes.data(), kLblsize.data(), kLblsize.size()) == 0;
}

VicarLabel ParseVicarLabel(std::span<const std::uint8_t> bytes, const std::string& source) {
  if (!LooksLikeVicar(bytes)) throw InputError(source + ": VICAR label does not parse: no LBLSIZE= at its start");
  // LBLSIZE is the first value and bounds the rest of the label.
  std::size_t pos = kLblsize.size();
  std::string size_text;
  while (pos < bytes.size() && std::isdigit(bytes[pos])) size_text += static_cast<char>(bytes[pos++]);
  VicarLabel label;
  label.label_size_bytes = ToInt(size_text, "LBLSIZE", source);
  if (label.label_size_bytes <= 0 || static_cast<std::uint64_t>(label.label_size_bytes) > bytes.size()) {
    throw InputError(source + ": VICAR label does not parse: LBLSIZE=" + size_text + " is past the end of the file (" +
                     std::to_string(bytes.size()) + " bytes)");
  }
  const std::string_view text(reinterpret_cast<const char*>(bytes.data()), label.label_size_bytes);
  label.items.push_back({"", "LBLSIZE", size_text, false});
  std::string section;
  while (pos < text.size()) {
    while (pos < text.size() && (text[pos] == ' ' || text[pos] == '\n' || text[pos] == '\r')) ++pos;
    if (pos >= text.size() || text[pos] == '\0') break;  // the label is padded with NULs
    const std::size_t equals = text.find('=', pos);
    if (equals == std::string_view::npos) {
      throw InputError(source + ": VICAR label does not parse: '" + std::string(text.substr(pos, 20)) +
                       "' has no '='");
    }
    std::string key(text.substr(pos, equals - pos));
    for (char c : key) {
      if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_') {
        throw InputError(source + ": VICAR label does not parse: bad key '" + key + "'");
      }
    }
    pos = equals + 1;
    std::string value;
    bool quoted = false;
    if (pos < text.size() && text[pos] == '\'') {
      quoted = true;
      ++pos;
      while (true) {
        if (pos >= text.size()) throw InputError(source + ": VICAR label does not parse: " + key + " is not closed");
        if (text[pos] == '\'') {
          if (pos + 1 < text.size() && text[pos + 1] == '\'') {  // '' is a quote inside a string
            value += '\'';
            pos += 2;
            continue;
          }
          ++pos;
          break;
        }
        value += text[pos++];
      }
    } else if (pos < text.size() && text[pos] == '(') {
      const std::size_t close = text.find(')', pos);
      if (close == std::string_view::npos) throw InputError(source + ": VICAR label does not parse: " + key + " list");
      value = std::string(text.substr(pos, close + 1 - pos));
      pos = close + 1;
    } else {
      const std::size_t start = pos;
      while (pos < text.size() && text[pos] != ' ' && text[pos] != '\0') ++pos;
      value = std::string(text.substr(start, pos - start));
    }
    if (key == "PROPERTY") section = value;
    if (key == "TASK") section = "TASK:" + value;
    label.items.push_back({section, std::move(key), std::move(value), quoted});
  }
  auto required = [&](const std::string& key) {
    const std::string value = label.Find(key);
    if (value.empty()) throw InputError(source + ": VICAR label has no " + key);
    return ToInt(value, key, source);
  };
  label.format = label.Find("FORMAT");
  label.organization = label.Find("ORG").empty() ? "BSQ" : label.Find("ORG");
  label.int_format = label.Find("INTFMT").empty() ? "LOW" : label.Find("INTFMT");
  // Counts kept as int: NL=4294967297 must be refused, not read as 1.
  auto required_int = [&](const std::string& key) {
    const std::int64_t value = required(key);
    if (value < std::numeric_limits<int>::min() || value > std::numeric_limits<int>::max()) {
      throw InputError(source + ": VICAR label's " + key + "=" + std::to_string(value) + " is out of range");
    }
    return static_cast<int>(value);
  };
  label.lines = required_int("NL");
  label.samples = required_int("NS");
  label.bands = label.Find("NB").empty() ? 1 : required_int("NB");
  label.record_size_bytes = required("RECSIZE");
  label.binary_header_records = label.Find("NLB").empty() ? 0 : required_int("NLB");
  label.binary_prefix_bytes = label.Find("NBB").empty() ? 0 : required_int("NBB");
  if (label.lines <= 0 || label.samples <= 0 || label.bands <= 0 || label.record_size_bytes <= 0 ||
      label.binary_header_records < 0 || label.binary_prefix_bytes < 0) {
    throw InputError(source + ": VICAR label has a non-positive NL, NS, NB or RECSIZE");
  }
  return label;
}

}  // namespace rovernav::io
