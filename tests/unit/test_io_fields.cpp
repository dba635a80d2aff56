// The one list of particle fields (SPH_PARTICLE_FIELDS): every field is resized, reordered,
// viewed, checkpointed and, when it has a .vtu name, written to the .vtu.
#include <gtest/gtest.h>

#include <hdf5.h>
#include "temp_dir_test.hpp"

#include <cstdint>
#include <cstring>
#include <set>
#include <string>
#include <type_traits>
#include <vector>

#include "io/checkpoint.hpp"
#include "io/checkpoint_state.hpp"
#include "io/output.hpp"
#include "sim/particles.hpp"

namespace {

namespace fs = std::filesystem;
using sph::FieldInfo;
using sph::FieldShape;
using sph::for_each_field;
using sph::kParticleFields;
using sph::Particles;

#define EXPECT_HAS(msg, part) EXPECT_NE(std::string(msg).find(part), std::string::npos) << (msg)

// A value of field `k` for particle `i` that no other (field, particle) pair has.
template <class V>
V tag(std::size_t k, std::size_t i) {
  if constexpr (requires { V::RowsAtCompileTime; }) {
    V v;
    for (int c = 0; c < V::RowsAtCompileTime; ++c) {
      v[c] = static_cast<double>(1000 * k + 10 * i + static_cast<std::size_t>(c) + 1);
    }
    return v;
  } else {
    return static_cast<V>(1000 * k + 10 * i + 1);
  }
}

// Particles whose every field holds tag(k, i), k the field's place in the list.
template <int D>
Particles<D> tagged(std::size_t n) {
  Particles<D> ps;
  ps.resize(n);
  std::size_t k = 0;
  for_each_field(ps, [&](const FieldInfo&, auto& v) {
    using V = typename std::decay_t<decltype(v)>::value_type;
    for (std::size_t i = 0; i < n; ++i) v[i] = tag<V>(k, i);
    ++k;
  });
  return ps;
}

// Every field of `ps` holds, at place j, the tag of particle from[j].
template <int D>
void expect_tags(const Particles<D>& ps, const std::vector<std::size_t>& from) {
  std::size_t k = 0;
  for_each_field(ps, [&](const FieldInfo& f, const auto& v) {
    using V = typename std::decay_t<decltype(v)>::value_type;
    ASSERT_EQ(v.size(), from.size()) << f.name;
    for (std::size_t j = 0; j < from.size(); ++j) {
      EXPECT_TRUE(v[j] == tag<V>(k, from[j])) << f.name << " at " << j;
    }
    ++k;
  });
}

TEST(ParticleFields, ListIsComplete) {
  std::set<std::string> names, datasets, arrays;
  for (const FieldInfo& f : kParticleFields) {
    EXPECT_TRUE(names.insert(f.name).second) << f.name;
    if (f.checkpoint != nullptr) {
      EXPECT_TRUE(datasets.insert(f.checkpoint).second) << f.checkpoint;
    } else {
      EXPECT_NE(f.vtu, nullptr) << f.name;  // a derived field exists for the output
    }
    if (f.vtu != nullptr) {
      EXPECT_TRUE(arrays.insert(f.vtu).second) << f.vtu;
    }
    ASSERT_NE(f.meaning, nullptr) << f.name;
    EXPECT_GT(std::strlen(f.meaning), 3u) << f.name;
  }
  EXPECT_EQ(sph::kParticleFieldCount, names.size());
  EXPECT_STREQ(sph::field_info(sph::Field::u).name, "u");
  EXPECT_STREQ(sph::field_info(sph::Field::id).checkpoint, "id");
  EXPECT_EQ(sph::field_info(sph::Field::disorder).checkpoint, nullptr);  // derived
  EXPECT_EQ(sph::field_info(sph::Field::m).vtu, nullptr);  // masses are not written to the .vtu
  EXPECT_EQ(sph::field_info(sph::Field::r).shape, FieldShape::Vector);
  EXPECT_EQ(sph::field_info(sph::Field::r).components(3), 3);
  EXPECT_EQ(sph::field_info(sph::Field::rho).components(3), 1);
}

TEST(ParticleFields, ResizePermuteCompactTouchEveryField) {
  Particles<2> ps = tagged<2>(5);
  ps.permute({3, 0, 4, 1, 2});
  expect_tags(ps, {3, 0, 4, 1, 2});
  ps.compact({1, 0, 1, 1, 0});
  expect_tags(ps, {3, 4, 1});
  ps.resize(2);
  expect_tags(ps, {3, 4});
  ps.resize(3);  // the new particle is zero in every field
  for_each_field(ps, [&](const FieldInfo& f, const auto& v) {
    using V = typename std::decay_t<decltype(v)>::value_type;
    ASSERT_EQ(v.size(), 3u) << f.name;
    EXPECT_TRUE(v[2] == sph::zero_value<V>()) << f.name;
  });
}

TEST(ParticleFields, PushBackGivesZeroPressure) {
  Particles<3> ps;
  ps.push_back(sph::Vec<3>(1, 2, 3), sph::Vec<3>(4, 5, 6), 0.5, 1000.0, 2, 77);
  for_each_field(ps, [&](const FieldInfo& f, const auto& v) { EXPECT_EQ(v.size(), 1u) << f.name; });
  EXPECT_EQ(ps.r[0], sph::Vec<3>(1, 2, 3));
  EXPECT_EQ(ps.u[0], sph::Vec<3>(4, 5, 6));
  EXPECT_EQ(ps.m[0], 0.5);
  EXPECT_EQ(ps.rho[0], 1000.0);
  EXPECT_EQ(ps.p[0], 0.0);
  EXPECT_EQ(ps.phase[0], 2);
  EXPECT_EQ(ps.id[0], 77);
}

TEST(ParticleFields, ViewSpansEveryField) {
  const Particles<1> ps = tagged<1>(4);
  const auto view = sph::make_view(ps, 0.5, 7, sph::Box<1>{});
  EXPECT_EQ(view.time, 0.5);
  EXPECT_EQ(view.step, 7);
  for_each_field(view, ps, [&](const FieldInfo& f, const auto& span, const auto& values) {
    EXPECT_EQ(span.data(), values.data()) << f.name;
    EXPECT_EQ(span.size(), values.size()) << f.name;
  });
}

using FieldFiles = sph::testing::TempDirTest;

// Each field is a dataset /particles/<checkpoint name> of n or n x dimension values.
TEST_F(FieldFiles, EveryFieldIsACheckpointDataset) {
  const Particles<2> ps = tagged<2>(3);
  sph::io::Checkpoint c;
  c.dimension = 2;
  for_each_field(ps, c, [&](const FieldInfo& f, const auto& from, auto& to) {
    if (f.checkpoint == nullptr) return;
    for (const auto& v : from) {
      if constexpr (requires { v.size(); }) {
        for (int k = 0; k < 2; ++k) to.push_back(v[k]);
      } else {
        to.push_back(v);
      }
    }
  });
  const fs::path file = dir_ / "c.h5";
  sph::io::write_checkpoint(file, c);
  const hid_t h = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(h, 0);
  for (const FieldInfo& f : kParticleFields) {
    if (f.checkpoint == nullptr) continue;  // a derived field: no dataset
    const std::string path = std::string("/particles/") + f.checkpoint;
    ASSERT_GT(H5Lexists(h, path.c_str(), H5P_DEFAULT), 0) << path;
    const hid_t d = H5Dopen2(h, path.c_str(), H5P_DEFAULT);
    const hid_t s = H5Dget_space(d);
    hsize_t dims[2] = {0, 0};
    const int rank = H5Sget_simple_extent_dims(s, dims, nullptr);
    EXPECT_EQ(rank, f.shape == FieldShape::Vector ? 2 : 1) << path;
    EXPECT_EQ(dims[0], 3u) << path;
    if (f.shape == FieldShape::Vector) {
      EXPECT_EQ(dims[1], 2u) << path;
    }
    H5Sclose(s);
    H5Dclose(d);
  }
  H5Fclose(h);
  const sph::io::Checkpoint back = sph::io::read_checkpoint(file);
  for_each_field(c, back, [&](const FieldInfo& f, const auto& a, const auto& b) {
    EXPECT_EQ(a, b) << f.name;
  });
  // A derived field comes back from a state as zeros.
  const auto state = sph::io::state_from_checkpoint<2>(back, file, "", "");
  EXPECT_EQ(state.particles.disorder, std::vector<double>(3, 0.0));
}

// The .vtu has a point array for each field with a .vtu name, and none for the others.
TEST_F(FieldFiles, FieldsWithAVtuNameAreVtuPointArrays) {
  const Particles<3> ps = tagged<3>(4);
  const fs::path file = dir_ / "p.vtu";
  sph::io::write_vtu<3>(file, sph::make_view(ps, 0.0, 0, sph::Box<3>{}));
  const std::string text = slurp(file);
  const std::string head = text.substr(0, text.find("<AppendedData"));
  for (const FieldInfo& f : kParticleFields) {
    if (f.vtu == nullptr) {
      EXPECT_EQ(head.find(std::string("Name=\"") + f.checkpoint + "\""), std::string::npos)
          << f.name;
      continue;
    }
    const std::string components = f.shape == FieldShape::Vector ? " NumberOfComponents=\"3\"" : "";
    EXPECT_HAS(head, std::string("Name=\"") + f.vtu + "\"" + components);
  }
  EXPECT_NO_THROW(sph::io::read_vtu(file));
}

}  // namespace
