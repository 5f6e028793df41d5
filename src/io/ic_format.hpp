// The format-specific half of the IC reader, private to io/: a format finds the files,
// reads their headers and the layout of their fields, and reads rows of one field.
// initial_conditions.cpp holds the shared half (the counts' and values' checks, the
// distribution over ranks), so every format is checked alike.
#pragma once
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "virial/io/initial_conditions.hpp"

namespace virial {

class InitialConditionsFormat {
 public:
  virtual ~InitialConditionsFormat() = default;

  // The files an InitCondFile names. Throws InputError naming what was tried.
  virtual std::vector<std::string> resolve(const std::string& init_cond_file) const = 0;

  // Reads the headers of info.files (already resolved) into info: per_file, total,
  // mass_table, time, box_size, flag_entropy, and per type the store fields present
  // (datasets). Checks every file against its own header: field lengths and shapes, the
  // fields the store requires (required_in_ics(), with the format's name for them).
  // Keeps what read_rows needs. Throws InputError naming the file.
  virtual void inspect(InitialConditionsInfo& info, const ParticleStore& store) = 0;

  // Rows [first, first + count) of type `type` of `field` in info.files[file], converted
  // to the field's element type, into target; nothing if that file has no such field.
  // Call after inspect.
  virtual void read_rows(const InitialConditionsInfo& info, std::size_t file, int type, const FieldInfo& field,
                         std::uint64_t first, std::uint64_t count, std::byte* target) const = 0;
};

std::unique_ptr<InitialConditionsFormat> make_hdf5_ic_format();
// ICFormat 1 (unnamed records) or 2 (named records).
std::unique_ptr<InitialConditionsFormat> make_gadget_binary_ic_format(IcFormat ic_format);

// Whether type `type` reads `field` from the ICs, and whether the ICs must provide it
// (Masses when MassTable[type] is 0).
bool field_applies(const FieldInfo& field, int type);
bool required_in_ics(const FieldInfo& field, int type, const InitialConditionsInfo& info);

}  // namespace virial
