// Frame ranges in the forms studios type: "1-240", "1-240x2", "1,5,10-20",
// "-10--1" (negative frames), with spaces allowed after commas.
#pragma once

#include "feathers/core/input_error.h"

#include <string>
#include <vector>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

/// The frames of a range, sorted and without repeats. Throws InputError
/// ("frame range '1-x': ...") for a malformed range, a step below 1, an end
/// before its start, or more than `limit` frames.
std::vector<int> parse_frame_range(const std::string& text, std::size_t limit = 1000000);

/// A frame number as file names carry it: at least four digits, zero-padded
/// ("0007", "0120", "12345", "-001").
std::string frame_digits(int frame);

FEATHERS_NAMESPACE_END
}  // namespace feathers
