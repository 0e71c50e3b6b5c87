#include "embree_support.h"

#include <stdexcept>
#include <string>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN
namespace embree {

namespace {

const char* error_name(RTCError e) {
  switch (e) {
    case RTC_ERROR_NONE: return "no error";
    case RTC_ERROR_UNKNOWN: return "unknown error";
    case RTC_ERROR_INVALID_ARGUMENT: return "invalid argument";
    case RTC_ERROR_INVALID_OPERATION: return "invalid operation";
    case RTC_ERROR_OUT_OF_MEMORY: return "out of memory";
    case RTC_ERROR_UNSUPPORTED_CPU: return "unsupported CPU";
    case RTC_ERROR_CANCELLED: return "cancelled";
  }
  return "unknown error";
}

// Embree reports errors per thread, through the callback and then through
// rtcGetDeviceError; the callback's message is kept for the exception.
thread_local std::string t_message;

void on_error(void*, RTCError code, const char* str) {
  t_message = std::string(error_name(code)) + (str ? std::string(": ") + str : std::string());
}

[[noreturn]] void raise(const char* who, const char* what, RTCError code) {
  std::string msg = t_message.empty() ? std::string(error_name(code)) : t_message;
  t_message.clear();
  throw std::runtime_error(std::string(who) + ": Embree " + what + ": " + msg);
}

}  // namespace

RTCDevice device() {
  static const RTCDevice d = [] {
    RTCDevice made = rtcNewDevice(nullptr);
    if (!made) raise("feathers", "rtcNewDevice", rtcGetDeviceError(nullptr));
    rtcSetDeviceErrorFunction(made, on_error, nullptr);
    return made;
  }();
  return d;
}

void clear_error() { t_message.clear(); }

void check(RTCDevice d, const char* who, const char* what) {
  const RTCError e = rtcGetDeviceError(d);
  if (e != RTC_ERROR_NONE) raise(who, what, e);
}

}  // namespace embree
FEATHERS_NAMESPACE_END
}  // namespace feathers
