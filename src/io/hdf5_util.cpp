#include "hdf5_util.hpp"

#include <stdexcept>

namespace virial::h5 {

void Handle::close() {
  if (id_ < 0) return;
  switch (H5Iget_type(id_)) {
    case H5I_FILE: H5Fclose(id_); break;
    case H5I_GROUP: H5Gclose(id_); break;
    case H5I_DATASET: H5Dclose(id_); break;
    case H5I_DATASPACE: H5Sclose(id_); break;
    case H5I_DATATYPE: H5Tclose(id_); break;
    case H5I_ATTR: H5Aclose(id_); break;
    case H5I_GENPROP_LST: H5Pclose(id_); break;
    default: break;
  }
  id_ = H5I_INVALID_HID;
}

void silence_errors() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }

bool exists(hid_t location, const std::string& name) { return H5Lexists(location, name.c_str(), H5P_DEFAULT) > 0; }

bool has_attribute(hid_t object, const std::string& name) { return H5Aexists(object, name.c_str()) > 0; }

namespace {
template <class T>
std::vector<T> read_attribute(hid_t object, const std::string& name, hid_t mem_type) {
  Handle attr(H5Aopen(object, name.c_str(), H5P_DEFAULT));
  if (!attr.valid()) throw std::runtime_error("attribute '" + name + "' is missing");
  Handle space(H5Aget_space(attr));
  hssize_t n = H5Sget_simple_extent_npoints(space);
  std::vector<T> values(n > 0 ? static_cast<std::size_t>(n) : 0);
  if (!values.empty() && H5Aread(attr, mem_type, values.data()) < 0)
    throw std::runtime_error("attribute '" + name + "' cannot be read as a number");
  return values;
}

template <class T>
void write_attribute_array(hid_t object, const std::string& name, const T* data, hsize_t n, hid_t mem_type,
                           bool scalar) {
  if (H5Aexists(object, name.c_str()) > 0) H5Adelete(object, name.c_str());
  Handle space(scalar ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, &n, nullptr));
  Handle attr(H5Acreate2(object, name.c_str(), mem_type, space, H5P_DEFAULT, H5P_DEFAULT));
  if (!attr.valid() || H5Awrite(attr, mem_type, data) < 0)
    throw std::runtime_error("cannot write attribute '" + name + "'");
}
}  // namespace

std::vector<double> read_attribute_doubles(hid_t object, const std::string& name) {
  return read_attribute<double>(object, name, H5T_NATIVE_DOUBLE);
}
std::vector<std::uint64_t> read_attribute_u64(hid_t object, const std::string& name) {
  return read_attribute<std::uint64_t>(object, name, H5T_NATIVE_UINT64);
}

std::string read_attribute_string(hid_t object, const std::string& name) {
  Handle attr(H5Aopen(object, name.c_str(), H5P_DEFAULT));
  if (!attr.valid()) throw std::runtime_error("attribute '" + name + "' is missing");
  Handle type(H5Aget_type(attr));
  if (H5Tget_class(type) != H5T_STRING) throw std::runtime_error("attribute '" + name + "' is not a string");
  if (H5Tis_variable_str(type) > 0) {
    char* text = nullptr;
    Handle mem(H5Tcopy(H5T_C_S1));
    H5Tset_size(mem, H5T_VARIABLE);
    H5Aread(attr, mem, &text);
    std::string out = text ? text : "";
    H5free_memory(text);
    return out;
  }
  std::size_t size = H5Tget_size(type);
  std::string out(size, '\0');
  H5Aread(attr, type, out.data());
  return out.substr(0, out.find('\0'));
}

void write_attribute(hid_t object, const std::string& name, const std::vector<double>& values) {
  write_attribute_array(object, name, values.data(), values.size(), H5T_NATIVE_DOUBLE, false);
}
void write_attribute(hid_t object, const std::string& name, double value) {
  write_attribute_array(object, name, &value, 1, H5T_NATIVE_DOUBLE, true);
}
void write_attribute(hid_t object, const std::string& name, const std::vector<std::uint64_t>& values) {
  write_attribute_array(object, name, values.data(), values.size(), H5T_NATIVE_UINT64, false);
}
void write_attribute(hid_t object, const std::string& name, std::int64_t value) {
  write_attribute_array(object, name, &value, 1, H5T_NATIVE_INT64, true);
}
void write_attribute(hid_t object, const std::string& name, int value) {
  write_attribute_array(object, name, &value, 1, H5T_NATIVE_INT, true);
}
void write_attribute(hid_t object, const std::string& name, const std::string& value) {
  if (H5Aexists(object, name.c_str()) > 0) H5Adelete(object, name.c_str());
  Handle type(H5Tcopy(H5T_C_S1));
  H5Tset_size(type, value.empty() ? 1 : value.size());
  H5Tset_strpad(type, H5T_STR_NULLTERM);
  Handle space(H5Screate(H5S_SCALAR));
  Handle attr(H5Acreate2(object, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT));
  std::string padded = value.empty() ? std::string(1, '\0') : value;
  if (!attr.valid() || H5Awrite(attr, type, padded.data()) < 0)
    throw std::runtime_error("cannot write attribute '" + name + "'");
}

hid_t memory_type(FieldType type) {
  switch (type) {
    case FieldType::Float64:
    case FieldType::Vec3: return H5T_NATIVE_DOUBLE;
    case FieldType::Int32: return H5T_NATIVE_INT32;
    case FieldType::Int64: return H5T_NATIVE_INT64;
    case FieldType::UInt64: return H5T_NATIVE_UINT64;
  }
  return H5T_NATIVE_DOUBLE;
}

Handle group_create_plist() {
  Handle plist(H5Pcreate(H5P_GROUP_CREATE));
  H5Pset_obj_track_times(plist, false);
  return plist;
}

Handle dataset_create_plist() {
  Handle plist(H5Pcreate(H5P_DATASET_CREATE));
  H5Pset_obj_track_times(plist, false);
  H5Pset_fill_time(plist, H5D_FILL_TIME_NEVER);
  return plist;
}

}  // namespace virial::h5
