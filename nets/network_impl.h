// Network's insides (private to nets/).
#pragma once

#include "nets/modules.h"
#include "nets/network.h"

namespace nets {

struct Network::Impl {
  NetSpec spec;
  Normalisation norm;
  std::string command;
  std::string written_by;
  detail::Net net{nullptr};
};

}  // namespace nets
