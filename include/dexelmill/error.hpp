// The one error type of set-up: thrown by Model::validate, the scenario reader, the key table, the
// G-code import and the material models' set-up; the message names the key, the value and the
// allowed range. Nothing per cycle throws (Simulator::update reports by Result and flags).
#pragma once

#include <stdexcept>

namespace dexelmill {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace dexelmill
