// Version of the feathers core and its inline namespace.
//
// The C++ core lives in a versioned inline namespace (feathers::v1) so that
// two builds of it loaded into one renderer process cannot clash.
#pragma once

#define FEATHERS_VERSION_MAJOR 0
#define FEATHERS_VERSION_MINOR 1
#define FEATHERS_VERSION_PATCH 0
#define FEATHERS_VERSION_STRING "0.1.0"

#define FEATHERS_NAMESPACE_BEGIN inline namespace v1 {
#define FEATHERS_NAMESPACE_END }
