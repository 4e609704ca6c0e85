#include "app/cli/args.hpp"
#include "core/io/text_words.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace ss::cli {

Args::Args(const std::vector<std::string>& words, const std::vector<OptionSpec>& specs,
           std::size_t max_positional) {
  for (std::size_t i = 0; i < words.size(); ++i) {
    const std::string& w = words[i];
    if (w.rfind("--", 0) != 0 || w.size() == 2) {
      if (positional_.size() >= max_positional)
        throw UsageError("unexpected argument " + quote_token(w));
      positional_.push_back(w);
      continue;
    }
    std::string name = w.substr(2), value;
    const auto eq = name.find('=');
    const bool inline_value = eq != std::string::npos;
    if (inline_value) value = name.substr(eq + 1), name = name.substr(0, eq);
    const OptionSpec* spec = nullptr;
    for (const auto& s : specs)
      if (s.name == name) spec = &s;
    if (!spec) throw UsageError("unknown option --" + one_line(name, 40));
    if (!spec->value.empty() && !inline_value) {
      if (i + 1 >= words.size())
        throw UsageError("--" + name + " needs a value (" + spec->value + ")");
      value = words[++i];
    } else if (spec->value.empty() && inline_value) {
      throw UsageError("--" + name + " takes no value");
    }
    if (values_.count(name) && !spec->repeatable) throw UsageError("--" + name + " given twice");
    values_[name] = value;
    all_values_[name].push_back(value);
  }
}

std::optional<std::string> Args::get(const std::string& name) const {
  auto it = values_.find(name);
  if (it == values_.end()) return std::nullopt;
  return it->second;
}

std::vector<std::string> Args::get_all(const std::string& name) const {
  auto it = all_values_.find(name);
  return it == all_values_.end() ? std::vector<std::string>{} : it->second;
}

int parse_int(const std::string& text, const std::string& option) {
  int v = 0;
  const auto [p, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || p != text.data() + text.size())
    throw UsageError("--" + option + ": " + quote_token(text) + " is not a whole number");
  return v;
}

namespace {

std::string range_text(const std::string& text, const std::string& option, double lo, double hi) {
  std::ostringstream out;
  out << "--" << option << ": " << one_line(text, 40) << " outside [" << lo << ", " << hi << "]";
  return out.str();
}

}  // namespace

double parse_real_in(const std::string& text, const std::string& option, double lo, double hi) {
  double v = 0;
  const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
  if (r.ec != std::errc() || r.ptr != text.data() + text.size() || !std::isfinite(v))
    throw UsageError("--" + option + ": " + quote_token(text) + " is not a number");
  if (v < lo || v > hi) throw UsageError(range_text(text, option, lo, hi));
  return v;
}

std::uint64_t parse_count_in(const std::string& text, const std::string& option, std::uint64_t lo,
                             std::uint64_t hi) {
  std::uint64_t v = 0;
  const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
  if (r.ec != std::errc() || r.ptr != text.data() + text.size())
    throw UsageError("--" + option + ": " + quote_token(text) +
                     " is not a non-negative whole number");
  if (v < lo || v > hi)
    throw UsageError("--" + option + ": " + one_line(text, 40) + " outside [" + std::to_string(lo) +
                     ", " + std::to_string(hi) + "]");
  return v;
}

std::pair<int, int> parse_size(const std::string& text, const std::string& option) {
  const auto x = text.find('x');
  if (x == std::string::npos)
    throw UsageError("--" + option + ": expected WxH, got " + quote_token(text));
  return {parse_int(text.substr(0, x), option), parse_int(text.substr(x + 1), option)};
}

std::vector<float> parse_floats(const std::string& text, std::size_t count,
                                const std::string& option) {
  std::vector<float> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      std::size_t used = 0;
      const float v = std::stof(item, &used);
      if (used != item.size() || !std::isfinite(v)) throw std::invalid_argument(item);
      out.push_back(v);
    } catch (const std::exception&) {
      throw UsageError("--" + option + ": " + quote_token(item) + " is not a number");
    }
  }
  if (out.size() != count)
    throw UsageError("--" + option + ": expected " + std::to_string(count) +
                     " comma-separated numbers");
  return out;
}

std::string default_text(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%g", value);
  return text;
}

std::string options_help(const std::vector<OptionSpec>& specs) {
  std::string out;
  for (const auto& s : specs) {
    std::string left = "  --" + s.name + (s.value.empty() ? "" : " " + s.value);
    if (left.size() < 26) left.resize(26, ' ');
    out += left + " " + s.help + (s.fallback.empty() ? "" : " (default " + s.fallback + ")") + "\n";
  }
  return out;
}

}  // namespace ss::cli
