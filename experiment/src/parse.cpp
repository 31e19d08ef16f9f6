#include "avsa/experiment/parse.hpp"

#include "avsa/common/error.hpp"

namespace avsa::experiment {

std::pair<std::string, double> parseNamedNumber(const std::string& option, const std::string& spec,
                                                const std::string& example) {
  const auto eq = spec.find('=');
  const auto value = eq == std::string::npos
                         ? std::nullopt
                         : parseNumber<double>(std::string_view(spec).substr(eq + 1));
  if (!value || eq == 0) {
    throw Error(option + " '" + spec + "': expected NAME=NUMBER, for example " + example);
  }
  return {spec.substr(0, eq), *value};
}

std::pair<int, int> parseSize(const std::string& option, const std::string& text) {
  const auto x = text.find('x');
  const auto w =
      x == std::string::npos ? std::nullopt : parseNumber<int>(std::string_view(text).substr(0, x));
  const auto h = x == std::string::npos ? std::nullopt
                                        : parseNumber<int>(std::string_view(text).substr(x + 1));
  if (!w || !h || *w < 1 || *h < 1) {
    throw Error(option + " '" + text + "': expected WIDTHxHEIGHT in pixels, for example 640x480");
  }
  return {*w, *h};
}

}  // namespace avsa::experiment
