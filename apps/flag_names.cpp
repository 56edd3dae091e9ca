#include "apps/flag_names.hpp"

#include <algorithm>
#include <regex>

namespace app {

std::string with_flags(const std::string& message) {
  // A field, and its value when one follows: up to a comma, a parenthesis, a colon, a space or the end.
  static const std::regex field(R"((ModelConfig|TrainOptions)::([a-z_]+)( = ([^,():\s]+))?)");
  std::string out;
  auto from = message.cbegin();
  for (std::sregex_iterator it(message.begin(), message.end(), field), end; it != end; ++it) {
    const std::smatch& m = *it;
    out.append(from, m[0].first);
    from = m[0].second;
    std::string key = m[2].str(), flag = "--" + key;
    std::replace(flag.begin(), flag.end(), '_', '-');
    // The matching terms' weights are named for their terms: --speed-match, --accel-match.
    const std::string matching = "_match_weight";
    if (key.size() > matching.size() && key.compare(key.size() - matching.size(), matching.size(), matching) == 0)
      flag.resize(flag.size() - std::string("-weight").size());
    if (key == "sample_units_from_training") flag = "--sample-units";  // a choice of two, not a switch
    const bool has_value = m[3].matched;
    const std::string value = m[4].str();
    if (!has_value)
      out += flag;
    else if (key == "dims")
      out += "the data's " + value + " dims";
    else if (key == "momentum")
      out += "momentum " + value + " (no option: the optimizer's)";
    else if (key == "residual" || key == "dual_decoder" || key == "adversarial_samples" || key == "linear_encoder" ||
             key == "linear_decoder")
      out += value == "true" ? flag : "--no-" + flag.substr(2);
    else if (key == "fused")
      out += flag + (value == "true" ? " 1" : " 0");
    else if (key == "sample_units_from_training")
      out += flag + (value == "true" ? " training" : " batch");
    else if (key == "actions")
      out += value == "0" ? "--no-conditional" : "--conditional (" + value + " actions)";
    else
      out += flag + " " + value;
  }
  out.append(from, message.cend());
  return out;
}

}  // namespace app
