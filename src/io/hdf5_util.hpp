// Small RAII and typed helpers over the HDF5 C API, private to io/.
#pragma once
#include <hdf5.h>

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "virial/core/particles.hpp"

namespace virial::h5 {

// Owns one HDF5 identifier and closes it with the right function.
class Handle {
 public:
  Handle() = default;
  explicit Handle(hid_t id) : id_(id) {}
  Handle(Handle&& o) noexcept : id_(std::exchange(o.id_, H5I_INVALID_HID)) {}
  Handle& operator=(Handle&& o) noexcept {
    if (this != &o) {
      close();
      id_ = std::exchange(o.id_, H5I_INVALID_HID);
    }
    return *this;
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle() { close(); }
  hid_t get() const { return id_; }
  operator hid_t() const { return id_; }
  bool valid() const { return id_ >= 0; }
  void close();

 private:
  hid_t id_ = H5I_INVALID_HID;
};

// Stops HDF5 from printing its error stack; virial reports errors itself.
void silence_errors();

bool exists(hid_t location, const std::string& name);      // link exists
bool has_attribute(hid_t object, const std::string& name);

std::vector<double> read_attribute_doubles(hid_t object, const std::string& name);
std::vector<std::uint64_t> read_attribute_u64(hid_t object, const std::string& name);
std::string read_attribute_string(hid_t object, const std::string& name);

void write_attribute(hid_t object, const std::string& name, const std::vector<double>& values);
void write_attribute(hid_t object, const std::string& name, double value);
void write_attribute(hid_t object, const std::string& name, const std::vector<std::uint64_t>& values);
void write_attribute(hid_t object, const std::string& name, std::int64_t value);
void write_attribute(hid_t object, const std::string& name, int value);
void write_attribute(hid_t object, const std::string& name, const std::string& value);

// The in-memory HDF5 type of a field element (Vec3: double, with 3 columns).
hid_t memory_type(FieldType type);

// Property lists for objects whose bytes must not depend on when they were written
// (modification times off), so that a restarted run writes identical files.
Handle group_create_plist();
Handle dataset_create_plist();

}  // namespace virial::h5
