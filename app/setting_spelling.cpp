#include "app/setting_spelling.h"

#include <algorithm>

namespace motionkb {

std::string FlagSpelling(std::string_view setting) {
  setting = setting.substr(0, setting.find('['));
  if (setting == "hold_seconds") return "--hold";
  if (setting == "max_sources") return "--sources";
  if (setting == "types") return "--type";
  std::string flag = "--" + std::string(setting);
  std::replace(flag.begin(), flag.end(), '_', '-');
  return flag;
}

std::string FieldSpelling(std::string_view setting) {
  return "field '" + std::string(setting) + "'";
}

}  // namespace motionkb
