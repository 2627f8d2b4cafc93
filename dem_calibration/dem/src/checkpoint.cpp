#include "suffusion/dem/checkpoint.hpp"

#include "suffusion/tools/atomic_file.hpp"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <vector>

namespace suffusion::dem {

namespace {
constexpr char magic[8] = {'S', 'U', 'F', 'D', 'E', 'M', 'C', 'K'};

std::uint64_t fnv1a(const unsigned char* data, std::size_t size) {
  std::uint64_t h = 1469598103934665603ull;
  for (std::size_t i = 0; i < size; ++i) {
    h ^= data[i];
    h *= 1099511628211ull;
  }
  return h;
}

struct Writer {
  std::vector<unsigned char> bytes;
  template <class T>
  void put(const T& value) {
    const auto* p = reinterpret_cast<const unsigned char*>(&value);
    bytes.insert(bytes.end(), p, p + sizeof(T));
  }
  void put_vector(const Vector3& v) {
    for (int k = 0; k < 3; ++k) put(v[k]);
  }
};

struct Reader {
  const std::vector<unsigned char>& bytes;
  std::size_t at = 0;
  std::string path;
  template <class T>
  T get() {
    if (at + sizeof(T) > bytes.size()) throw CheckpointError(path + ": truncated checkpoint");
    T value;
    std::memcpy(&value, bytes.data() + at, sizeof(T));
    at += sizeof(T);
    return value;
  }
  Vector3 get_vector() {
    Vector3 v;
    for (int k = 0; k < 3; ++k) v[k] = get<double>();
    return v;
  }
};
}  // namespace

void write_checkpoint(const Scene& scene, const std::string& path) {
  Writer w;
  for (char c : magic) w.put(c);
  w.put(static_cast<std::uint32_t>(checkpoint_version));
  const Particles& p = scene.particles;
  w.put(static_cast<std::uint64_t>(p.size()));
  w.put(p.density);
  for (std::size_t i = 0; i < p.size(); ++i) {
    w.put(p.identifier[i]);
    w.put(p.radius[i]);
    w.put_vector(p.position[i]);
    w.put_vector(p.velocity[i]);
    w.put_vector(p.angular_velocity[i]);
  }
  for (const Wall& wl : scene.walls.wall) {
    w.put(wl.position);
    w.put(static_cast<std::int32_t>(wl.control));
    w.put(wl.velocity);
    w.put(wl.target_stress);
    w.put(wl.mean_velocity);
  }
  w.put(scene.walls.servo_gain);
  w.put(scene.walls.servo_memory);
  w.put(scene.walls.servo_max_strain_rate);
  w.put(scene.law.stiffness_per_diameter);
  w.put(scene.law.stiffness_ratio);
  w.put(scene.law.friction_deg);
  w.put(scene.integrator.damping);
  w.put(scene.time);
  w.put(scene.time_step);
  w.put(scene.step_count);
  w.put(scene.time_step_fraction);
  w.put(scene.skin_fraction);
  w.put_vector(scene.reference_lengths);
  w.put(scene.initial_mass);
  w.put(static_cast<std::uint64_t>(scene.initial_count));
  w.put(scene.extracted_mass);
  const NeighbourList& pairs = scene.neighbours;
  const ContactHistory& contacts = scene.contacts;
  std::uint64_t touching = 0;
  for (std::size_t q = 0; q < pairs.size(); ++q) touching += contacts.touching(q) ? 1 : 0;
  w.put(touching);
  for (std::size_t q = 0; q < pairs.size(); ++q) {
    if (!contacts.touching(q)) continue;
    w.put(p.identifier[pairs.first[q]]);
    w.put(p.identifier[pairs.second[q]]);
    w.put_vector(contacts.springs[q].normal);
    w.put_vector(contacts.springs[q].shear);
  }
  const std::uint64_t checksum = fnv1a(w.bytes.data(), w.bytes.size());
  w.put(checksum);

  tools::AtomicFile file(path);
  file.stream().write(reinterpret_cast<const char*>(w.bytes.data()), static_cast<std::streamsize>(w.bytes.size()));
  file.commit();
}

Scene read_checkpoint(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CheckpointError(path + ": cannot open checkpoint");
  std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (bytes.size() < sizeof(magic) + 4 + 8 || std::memcmp(bytes.data(), magic, sizeof(magic)) != 0)
    throw CheckpointError(path + ": not a suffusion-dem checkpoint (bad magic)");
  std::uint64_t stored;
  std::memcpy(&stored, bytes.data() + bytes.size() - 8, 8);
  if (fnv1a(bytes.data(), bytes.size() - 8) != stored)
    throw CheckpointError(path + ": checksum mismatch (corrupted or truncated checkpoint)");
  Reader r{bytes, sizeof(magic), path};
  const auto version = r.get<std::uint32_t>();
  if (version != checkpoint_version)
    throw CheckpointError(path + ": unsupported checkpoint version " + std::to_string(version));
  Scene scene;
  Particles& p = scene.particles;
  const auto n = r.get<std::uint64_t>();
  if (n > (bytes.size() / 76)) throw CheckpointError(path + ": inconsistent particle count");
  p.density = r.get<double>();
  for (std::uint64_t i = 0; i < n; ++i) {
    const auto id = r.get<std::uint32_t>();
    const double radius = r.get<double>();
    const Vector3 x = r.get_vector();
    p.add(x, radius, id);
    p.velocity.back() = r.get_vector();
    p.angular_velocity.back() = r.get_vector();
  }
  for (Wall& wl : scene.walls.wall) {
    wl.position = r.get<double>();
    const auto control = r.get<std::int32_t>();
    if (control < 0 || control > 2) throw CheckpointError(path + ": bad wall control");
    wl.control = static_cast<WallControl>(control);
    wl.velocity = r.get<double>();
    wl.target_stress = r.get<double>();
    wl.mean_velocity = r.get<double>();
  }
  scene.walls.servo_gain = r.get<double>();
  scene.walls.servo_memory = r.get<double>();
  scene.walls.servo_max_strain_rate = r.get<double>();
  scene.law.stiffness_per_diameter = r.get<double>();
  scene.law.stiffness_ratio = r.get<double>();
  scene.law.friction_deg = r.get<double>();
  scene.integrator.damping = r.get<double>();
  scene.time = r.get<double>();
  scene.time_step = r.get<double>();
  scene.step_count = r.get<std::uint64_t>();
  scene.time_step_fraction = r.get<double>();
  scene.skin_fraction = r.get<double>();
  scene.reference_lengths = r.get_vector();
  scene.initial_mass = r.get<double>();
  scene.initial_count = static_cast<std::size_t>(r.get<std::uint64_t>());
  scene.extracted_mass = r.get<double>();
  const auto touching = r.get<std::uint64_t>();
  struct Stored {
    std::uint32_t a, b;
    Vector3 normal, shear;
  };
  std::vector<Stored> contacts;
  for (std::uint64_t c = 0; c < touching; ++c) {
    Stored s;
    s.a = r.get<std::uint32_t>();
    s.b = r.get<std::uint32_t>();
    s.normal = r.get_vector();
    s.shear = r.get_vector();
    contacts.push_back(s);
  }
  if (r.at + 8 != bytes.size()) throw CheckpointError(path + ": trailing bytes in checkpoint");
  // Neighbour list, then restore the touching contacts by identifier.
  scene.rebuild_neighbours();
  std::vector<std::size_t> index_of_identifier;
  std::uint32_t max_id = 0;
  for (std::uint32_t id : p.identifier) max_id = std::max(max_id, id);
  index_of_identifier.assign(static_cast<std::size_t>(max_id) + 1, static_cast<std::size_t>(-1));
  for (std::size_t i = 0; i < p.size(); ++i) index_of_identifier[p.identifier[i]] = i;
  for (const Stored& s : contacts) {
    if (s.a > max_id || s.b > max_id) throw CheckpointError(path + ": contact names an unknown particle");
    const std::size_t i = index_of_identifier[s.a], j = index_of_identifier[s.b];
    const std::size_t q = i < p.size() && j < p.size()
                              ? scene.neighbours.find(static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j))
                              : scene.neighbours.size();
    if (q == scene.neighbours.size()) throw CheckpointError(path + ": stored contact not found among neighbours");
    scene.contacts.springs[q] = {s.normal, s.shear};
  }
  return scene;
}

}  // namespace suffusion::dem
