#include "virial/core/particles.hpp"

#include <cstring>
#include <stdexcept>

namespace virial {

std::size_t element_size(FieldType type) {
  switch (type) {
    case FieldType::Float64: return sizeof(double);
    case FieldType::Int32: return sizeof(std::int32_t);
    case FieldType::Int64: return sizeof(std::int64_t);
    case FieldType::UInt64: return sizeof(std::uint64_t);
    case FieldType::Vec3: return sizeof(Vec3);
  }
  return 0;
}

int components(FieldType type) { return type == FieldType::Vec3 ? 3 : 1; }

ParticleStore::ParticleStore() {
  using namespace field_flags;
  const auto all = FieldScope::AllParticles;
  core_.position = add_field({"Coordinates", FieldType::Vec3, all, state | snapshot | from_ics | required_in_ics,
                              "internal length", "position"});
  core_.velocity = add_field({"Velocities", FieldType::Vec3, all, state | snapshot | from_ics | required_in_ics,
                              "internal velocity", "velocity, kicked to the middle of the particle's step"});
  core_.mass = add_field({"Masses", FieldType::Float64, all, state | snapshot | from_ics, "internal mass", "mass"});
  core_.id = add_field({"ParticleIDs", FieldType::UInt64, all, state | snapshot | from_ics | required_in_ics, "",
                        "unique particle identifier"});
  core_.type = add_field({"ParticleType", FieldType::Int32, all, state, "", "GADGET particle type 0..5"});
  core_.time_bin = add_field({"TimeBin", FieldType::Int32, all, state, "",
                              "log2 of the step in integer-timeline ticks"});
  core_.step_end = add_field({"StepEnd", FieldType::Int64, all, state, "ticks",
                              "integer time at which the current step ends (the particle is active then)"});
  core_.velocity_ticks = add_field({"VelocityTicks", FieldType::Int64, all, state, "ticks",
                                    "integer time the velocity (and entropy) is kicked to: mid-step"});
  core_.acceleration = add_field({"TotalAcceleration", FieldType::Vec3, all, state, "internal acceleration",
                                  "sum of all forces per unit mass at the last force computation"});
  core_.key = add_field({"PeanoHilbertKey", FieldType::UInt64, all, exchange, "", "domain key"});
  core_.cost = add_field({"WorkCost", FieldType::Float64, all, state, "", "work estimate for load balance"});
  core_.internal_energy = add_field({"InternalEnergy", FieldType::Float64, FieldScope::Gas,
                                     state | snapshot | from_ics | required_in_ics, "internal energy per mass",
                                     "thermal energy per unit mass u"});
}

FieldId ParticleStore::add_field(const FieldInfo& info) {
  if (auto existing = find(info.name)) {
    const FieldInfo& have = fields_[*existing].info;
    if (have.type != info.type || have.scope != info.scope || have.flags != info.flags)
      throw std::logic_error("field '" + info.name + "' registered twice with different properties");
    return *existing;
  }
  Field field{info, {}};
  std::size_t n = info.scope == FieldScope::Gas ? gas_ : total_;
  field.data.resize(n * element_size(info.type));
  fields_.push_back(std::move(field));
  return static_cast<FieldId>(fields_.size()) - 1;
}

std::optional<FieldId> ParticleStore::find(const std::string& name) const {
  for (std::size_t i = 0; i < fields_.size(); ++i)
    if (fields_[i].info.name == name) return static_cast<FieldId>(i);
  return std::nullopt;
}

std::size_t ParticleStore::length(FieldId id) const {
  return fields_[id].info.scope == FieldScope::Gas ? gas_ : total_;
}

void ParticleStore::resize(std::size_t gas, std::size_t total) {
  if (gas > total) throw std::logic_error("ParticleStore::resize: more gas than particles");
  // Non-gas particles sit after the gas: keep them in place relative to the gas end.
  for (auto& f : fields_) {
    std::size_t es = element_size(f.info.type);
    if (f.info.scope == FieldScope::Gas) {
      f.data.resize(gas * es);
    } else {
      std::vector<std::byte> next(total * es);
      std::size_t keep_gas = std::min(gas, gas_);
      std::memcpy(next.data(), f.data.data(), keep_gas * es);
      std::size_t keep_other = std::min(total - gas, total_ - gas_);
      std::memcpy(next.data() + gas * es, f.data.data() + gas_ * es, keep_other * es);
      f.data.swap(next);
    }
  }
  gas_ = gas;
  total_ = total;
}

std::size_t ParticleStore::packed_size(bool gas, unsigned flag) const {
  std::size_t bytes = 0;
  for (const auto& f : fields_)
    if ((f.info.flags & flag) && (gas || f.info.scope != FieldScope::Gas)) bytes += element_size(f.info.type);
  return bytes;
}

void ParticleStore::pack(std::size_t i, unsigned flag, std::byte* out) const {
  bool gas = i < gas_;
  for (const auto& f : fields_) {
    if (!(f.info.flags & flag) || (!gas && f.info.scope == FieldScope::Gas)) continue;
    std::size_t es = element_size(f.info.type);
    std::memcpy(out, f.data.data() + i * es, es);
    out += es;
  }
}

void ParticleStore::unpack(std::size_t i, unsigned flag, const std::byte* in) {
  bool gas = i < gas_;
  for (auto& f : fields_) {
    if (!(f.info.flags & flag) || (!gas && f.info.scope == FieldScope::Gas)) continue;
    std::size_t es = element_size(f.info.type);
    std::memcpy(f.data.data() + i * es, in, es);
    in += es;
  }
}

void ParticleStore::permute(std::span<const std::size_t> order) {
  if (order.size() != total_) throw std::logic_error("ParticleStore::permute: wrong length");
  for (std::size_t k = 0; k < gas_; ++k)
    if (order[k] >= gas_) throw std::logic_error("ParticleStore::permute: gas must stay first");
  for (auto& f : fields_) {
    std::size_t es = element_size(f.info.type);
    std::size_t n = f.info.scope == FieldScope::Gas ? gas_ : total_;
    std::vector<std::byte> next(n * es);
    for (std::size_t k = 0; k < n; ++k) std::memcpy(next.data() + k * es, f.data.data() + order[k] * es, es);
    f.data.swap(next);
  }
}

}  // namespace virial
