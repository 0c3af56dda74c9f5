#pragma once
// Decoding of raw LCM buffers with a reason on failure. Nodes subscribe raw (not
// typed) so that a message that does not decode is counted instead of silently dropped.
#include <lcm/lcm-cpp.hpp>

#include <string>

#include "core/common/result.h"

namespace sonarfleet::bridge {

template <typename T>
Result<T> Decode(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  T msg;
  if (rbuf == nullptr || rbuf->data == nullptr ||
      msg.decode(rbuf->data, 0, static_cast<int>(rbuf->data_size)) < 0) {
    return Result<T>::Failure(channel + ": " + std::to_string(rbuf ? rbuf->data_size : 0) +
                              " bytes do not decode as " + T::getTypeName());
  }
  return msg;
}

}  // namespace sonarfleet::bridge
