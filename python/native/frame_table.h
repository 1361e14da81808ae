// Frames as a numpy structured array: one record per frame, one field per field of
// proto::Frame (its name and type; the 12-wide arrays as (12,) subarrays, NaN where a frame
// has fewer), taken from the descriptor so a field added to frame.proto appears here too.
// The spike bits (bytes, only while watched) are left out.
#pragma once

#include <pybind11/numpy.h>

#include <cstddef>
#include <memory>

#include "proto/frame.pb.h"

namespace flocke::python {

class FrameTable {
 public:
  // The records' dtype, the same for every table.
  static pybind11::dtype dtype();

  // Room for `frames` records without growing (a session's frame_count).
  void reserve(std::size_t frames);
  // Appends one record; needs no GIL, so a long read fills the table with it released.
  void add(const proto::Frame& frame);
  std::size_t size() const;
  // The records as a numpy array (a copy: the table can be dropped after).
  pybind11::array to_numpy() const;

 private:
  // Not a std::vector: its resize would zero every record before it is written.
  std::unique_ptr<std::byte[]> bytes_;
  std::size_t used_bytes_ = 0;
  std::size_t capacity_bytes_ = 0;
};

}  // namespace flocke::python
