#include "core/io/file_error.hpp"
#include "core/io/npz_archive.hpp"
#include "support/deflate.hpp"
#include "support/test_paths.hpp"

#include <gtest/gtest.h>
#include <zlib.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace ss {
namespace {

using Bytes = std::vector<std::uint8_t>;

fs::path out_dir() {
  // One folder per test: ctest runs the tests of this file as parallel processes.
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path dir = test::output_dir("npz_archive") / (info ? info->name() : "shared");
  fs::create_directories(dir);
  return dir;
}

fs::path spit(const std::string& name, const Bytes& bytes) {
  const fs::path p = out_dir() / name;
  // A new file each time: ext4 flushes a file truncated and rewritten in place on close, which
  // makes thousands of rewrites slow.
  fs::remove(p);
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
  return p;
}

template <class T>
void put(Bytes& out, T v) {
  std::uint8_t b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  out.insert(out.end(), b, b + sizeof(T));
}

template <class T>
void poke(Bytes& bytes, std::size_t at, T v) {
  std::memcpy(bytes.data() + at, &v, sizeof(T));
}

template <class T>
Bytes raw(const std::vector<T>& values) {
  Bytes b(values.size() * sizeof(T));
  if (!b.empty()) std::memcpy(b.data(), values.data(), b.size());
  return b;
}

// A .npy stream as numpy.lib.format writes it: magic, version, header length, the header
// dictionary padded with spaces to a multiple of 64 bytes and ended by a newline, the data.
Bytes npy(const std::string& descr, const std::string& shape, const Bytes& body,
          bool fortran = false, int version = 1, const std::string& dict = {}) {
  std::string h = dict.empty() ? "{'descr': '" + descr +
                                     "', 'fortran_order': " + (fortran ? "True" : "False") +
                                     ", 'shape': " + shape + ", }"
                               : dict;
  const std::size_t prefix = version == 1 ? 10 : 12;
  while ((prefix + h.size() + 1) % 64 != 0) h += ' ';
  h += '\n';
  Bytes out = {0x93, 'N', 'U', 'M', 'P', 'Y', static_cast<std::uint8_t>(version), 0};
  if (version == 1)
    put<std::uint16_t>(out, static_cast<std::uint16_t>(h.size()));
  else
    put<std::uint32_t>(out, static_cast<std::uint32_t>(h.size()));
  out.insert(out.end(), h.begin(), h.end());
  out.insert(out.end(), body.begin(), body.end());
  return out;
}

std::uint32_t crc_of(const Bytes& b) {
  return static_cast<std::uint32_t>(::crc32(0L, b.data(), static_cast<uInt>(b.size())));
}

struct ZipEntry {
  std::string name;
  Bytes data;
  bool deflate = false;
  bool zip64_local = false;    // numpy's habit: saturated sizes plus a zip64 extra field
  bool zip64_central = false;  // saturated sizes and offset in the central directory
  std::uint16_t flags = 0;
};

struct Zip {
  Bytes bytes;
  std::vector<std::size_t> local_at, data_at, central_at;
  std::size_t cd_offset = 0, end_at = 0;
};

Zip make_zip(const std::vector<ZipEntry>& entries, bool zip64_end = false) {
  Zip z;
  struct Meta {
    std::uint32_t crc;
    std::uint64_t csize, usize;
  };
  std::vector<Meta> meta;
  for (const ZipEntry& e : entries) {
    const Bytes payload = e.deflate ? test::deflate_raw(e.data) : e.data;
    const Meta m{crc_of(e.data), payload.size(), e.data.size()};
    meta.push_back(m);
    z.local_at.push_back(z.bytes.size());
    Bytes& b = z.bytes;
    put<std::uint32_t>(b, 0x04034b50);
    put<std::uint16_t>(b, e.zip64_local ? 45 : 20);
    put<std::uint16_t>(b, e.flags);
    put<std::uint16_t>(b, e.deflate ? 8 : 0);
    put<std::uint16_t>(b, 0);
    put<std::uint16_t>(b, 0x21);
    put<std::uint32_t>(b, m.crc);
    put<std::uint32_t>(b, e.zip64_local ? 0xFFFFFFFF : static_cast<std::uint32_t>(m.csize));
    put<std::uint32_t>(b, e.zip64_local ? 0xFFFFFFFF : static_cast<std::uint32_t>(m.usize));
    put<std::uint16_t>(b, static_cast<std::uint16_t>(e.name.size()));
    put<std::uint16_t>(b, e.zip64_local ? 20 : 0);
    b.insert(b.end(), e.name.begin(), e.name.end());
    if (e.zip64_local) {
      put<std::uint16_t>(b, 1);
      put<std::uint16_t>(b, 16);
      put<std::uint64_t>(b, m.usize);
      put<std::uint64_t>(b, m.csize);
    }
    z.data_at.push_back(b.size());
    b.insert(b.end(), payload.begin(), payload.end());
  }
  z.cd_offset = z.bytes.size();
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const ZipEntry& e = entries[i];
    const Meta& m = meta[i];
    Bytes& b = z.bytes;
    z.central_at.push_back(b.size());
    put<std::uint32_t>(b, 0x02014b50);
    put<std::uint16_t>(b, 45);
    put<std::uint16_t>(b, e.zip64_central ? 45 : 20);
    put<std::uint16_t>(b, e.flags);
    put<std::uint16_t>(b, e.deflate ? 8 : 0);
    put<std::uint16_t>(b, 0);
    put<std::uint16_t>(b, 0x21);
    put<std::uint32_t>(b, m.crc);
    put<std::uint32_t>(b, e.zip64_central ? 0xFFFFFFFF : static_cast<std::uint32_t>(m.csize));
    put<std::uint32_t>(b, e.zip64_central ? 0xFFFFFFFF : static_cast<std::uint32_t>(m.usize));
    put<std::uint16_t>(b, static_cast<std::uint16_t>(e.name.size()));
    put<std::uint16_t>(b, e.zip64_central ? 28 : 0);
    put<std::uint16_t>(b, 0);
    put<std::uint16_t>(b, 0);
    put<std::uint16_t>(b, 0);
    put<std::uint32_t>(b, 0);
    put<std::uint32_t>(b, e.zip64_central ? 0xFFFFFFFF : static_cast<std::uint32_t>(z.local_at[i]));
    b.insert(b.end(), e.name.begin(), e.name.end());
    if (e.zip64_central) {
      put<std::uint16_t>(b, 1);
      put<std::uint16_t>(b, 24);
      put<std::uint64_t>(b, m.usize);
      put<std::uint64_t>(b, m.csize);
      put<std::uint64_t>(b, z.local_at[i]);
    }
  }
  const std::uint64_t cd_size = z.bytes.size() - z.cd_offset;
  Bytes& b = z.bytes;
  if (zip64_end) {
    const std::uint64_t z64 = b.size();
    put<std::uint32_t>(b, 0x06064b50);
    put<std::uint64_t>(b, 44);
    put<std::uint16_t>(b, 45);
    put<std::uint16_t>(b, 45);
    put<std::uint32_t>(b, 0);
    put<std::uint32_t>(b, 0);
    put<std::uint64_t>(b, entries.size());
    put<std::uint64_t>(b, entries.size());
    put<std::uint64_t>(b, cd_size);
    put<std::uint64_t>(b, z.cd_offset);
    put<std::uint32_t>(b, 0x07064b50);
    put<std::uint32_t>(b, 0);
    put<std::uint64_t>(b, z64);
    put<std::uint32_t>(b, 1);
  }
  z.end_at = b.size();
  put<std::uint32_t>(b, 0x06054b50);
  put<std::uint16_t>(b, 0);
  put<std::uint16_t>(b, 0);
  put<std::uint16_t>(b, zip64_end ? 0xFFFF : static_cast<std::uint16_t>(entries.size()));
  put<std::uint16_t>(b, zip64_end ? 0xFFFF : static_cast<std::uint16_t>(entries.size()));
  put<std::uint32_t>(b, zip64_end ? 0xFFFFFFFF : static_cast<std::uint32_t>(cd_size));
  put<std::uint32_t>(b, zip64_end ? 0xFFFFFFFF : static_cast<std::uint32_t>(z.cd_offset));
  put<std::uint16_t>(b, 0);
  return z;
}

// Written by Python's zipfile the way numpy.savez does (zip64 local headers, force_zip64), with
// a.npy = float64 (2, 3) [0.5, -1.25, 3, 1e-3, 2^40, -0] and b.npy = int32 (4,)
// [7, -8, 2^31 - 1, -2^31]; stored, then deflated as numpy.savez_compressed does.
const char kPythonStored[] =
    "\x50\x4b\x03\x04\x2d\x00\x00\x00\x00\x00\x00\x00\x21\x00\x98\x6d\x94\xd3\xff\xff\xff\xff\xff"
    "\xff"
    "\xff\xff\x05\x00\x14\x00\x61\x2e\x6e\x70\x79\x01\x00\x10\x00\xb0\x00\x00\x00\x00\x00\x00\x00"
    "\xb0"
    "\x00\x00\x00\x00\x00\x00\x00\x93\x4e\x55\x4d\x50\x59\x01\x00\x76\x00\x7b\x27\x64\x65\x73\x63"
    "\x72"
    "\x27\x3a\x20\x27\x3c\x66\x38\x27\x2c\x20\x27\x66\x6f\x72\x74\x72\x61\x6e\x5f\x6f\x72\x64\x65"
    "\x72"
    "\x27\x3a\x20\x46\x61\x6c\x73\x65\x2c\x20\x27\x73\x68\x61\x70\x65\x27\x3a\x20\x28\x32\x2c\x20"
    "\x33"
    "\x29\x2c\x20\x7d\x20\x20\x20\x20\x20\x20\x20\x20\x20\x20\x20\x20\x20\x20\x20\x20\x20\x20\x20"
    "\x20"
    "\x20\x20\x20\x20\x20\x20\x20\x20\x20\x20\x20\x20\x20\x20\x20\x20\x20\x20\x20\x20\x20\x20\x20"
    "\x20"
    "\x20\x20\x20\x20\x20\x20\x20\x20\x20\x20\x20\x20\x20\x20\x0a\x00\x00\x00\x00\x00\x00\xe0\x3f"
    "\x00"
    "\x00\x00\x00\x00\x00\xf4\xbf\x00\x00\x00\x00\x00\x00\x08\x40\xfc\xa9\xf1\xd2\x4d\x62\x50\x3f"
    "\x00"
    "\x00\x00\x00\x00\x00\x70\x42\x00\x00\x00\x00\x00\x00\x00\x80\x50\x4b\x03\x04\x2d\x00\x00\x00"
    "\x00"
    "\x00\x00\x00\x21\x00\x4c\xab\xe3\xd4\xff\xff\xff\xff\xff\xff\xff\xff\x05\x00\x14\x00\x62\x2e"
    "\x6e"
    "\x70\x79\x01\x00\x10\x00\x90\x00\x00\x00\x00\x00\x00\x00\x90\x00\x00\x00\x00\x00\x00\x00\x93"
    "\x4e"
    "\x55\x4d\x50\x59\x01\x00\x76\x00\x7b\x27\x64\x65\x73\x63\x72\x27\x3a\x20\x27\x3c\x69\x34\x27"
    "\x2c"
    "\x20\x27\x66\x6f\x72\x74\x72\x61\x6e\x5f\x6f\x72\x64\x65\x72\x27\x3a\x20\x46\x61\x6c\x73\x65"
    "\x2c"
    "\x20\x27\x73\x68\x61\x70\x65\x27\x3a\x20\x28\x34\x2c\x29\x2c\x20\x7d\x20\x20\x20\x20\x20\x20"
    "\x20"
    "\x20\x20\x20\x20\x20\x20\x20\x20\x20\x20\x20\x20\x20\x20\x20\x20\x20\x20\x20\x20\x20\x20\x20"
    "\x20"
    "\x20\x20\x20\x20\x20\x20\x20\x20\x20\x20\x20\x20\x20\x20\x20\x20\x20\x20\x20\x20\x20\x20\x20"
    "\x20"
    "\x20\x20\x20\x20\x20\x0a\x07\x00\x00\x00\xf8\xff\xff\xff\xff\xff\xff\x7f\x00\x00\x00\x80\x50"
    "\x4b"
    "\x01\x02\x2d\x03\x2d\x00\x00\x00\x00\x00\x00\x00\x21\x00\x98\x6d\x94\xd3\xb0\x00\x00\x00\xb0"
    "\x00"
    "\x00\x00\x05\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x80\x01\x00\x00\x00\x00\x61\x2e\x6e"
    "\x70"
    "\x79\x50\x4b\x01\x02\x2d\x03\x2d\x00\x00\x00\x00\x00\x00\x00\x21\x00\x4c\xab\xe3\xd4\x90\x00"
    "\x00"
    "\x00\x90\x00\x00\x00\x05\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x80\x01\xe7\x00\x00\x00"
    "\x62"
    "\x2e\x6e\x70\x79\x50\x4b\x05\x06\x00\x00\x00\x00\x02\x00\x02\x00\x66\x00\x00\x00\xae\x01\x00"
    "\x00"
    "\x00\x00";
const char kPythonDeflated[] =
    "\x50\x4b\x03\x04\x2d\x00\x00\x00\x08\x00\x00\x00\x21\x00\x98\x6d\x94\xd3\xff\xff\xff\xff\xff"
    "\xff"
    "\xff\xff\x05\x00\x14\x00\x61\x2e\x6e\x70\x79\x01\x00\x10\x00\xb0\x00\x00\x00\x00\x00\x00\x00"
    "\x61"
    "\x00\x00\x00\x00\x00\x00\x00\x9b\xec\x17\xea\x1b\x10\xc9\xc8\x50\xc6\x50\xad\x9e\x92\x5a\x9c"
    "\x5c"
    "\xa4\x6e\xa5\xa0\x6e\x93\x66\xa1\xae\xa3\xa0\x9e\x96\x5f\x54\x52\x94\x98\x17\x9f\x5f\x94\x92"
    "\x0a"
    "\x12\x77\x4b\xcc\x29\x4e\x05\x8a\x17\x67\x24\x16\xa4\x02\xf9\x1a\x46\x3a\x0a\xc6\x9a\x3a\x0a"
    "\xb5"
    "\x0a\x64\x03\x2e\x06\x30\x78\x60\x0f\xa1\xbf\xec\x87\xd0\x1c\x0e\x7f\x56\x7e\xbc\xe4\x9b\x14"
    "\x00"
    "\x15\x2f\x70\x82\xd0\x0c\x0d\x00\x50\x4b\x03\x04\x2d\x00\x00\x00\x08\x00\x00\x00\x21\x00\x4c"
    "\xab"
    "\xe3\xd4\xff\xff\xff\xff\xff\xff\xff\xff\x05\x00\x14\x00\x62\x2e\x6e\x70\x79\x01\x00\x10\x00"
    "\x90"
    "\x00\x00\x00\x00\x00\x00\x00\x50\x00\x00\x00\x00\x00\x00\x00\x9b\xec\x17\xea\x1b\x10\xc9\xc8"
    "\x50"
    "\xc6\x50\xad\x9e\x92\x5a\x9c\x5c\xa4\x6e\xa5\xa0\x6e\x93\x69\xa2\xae\xa3\xa0\x9e\x96\x5f\x54"
    "\x52"
    "\x94\x98\x17\x9f\x5f\x94\x92\x0a\x12\x77\x4b\xcc\x29\x4e\x05\x8a\x17\x67\x24\x16\xa4\x02\xf9"
    "\x1a"
    "\x26\x3a\x9a\x3a\x0a\xb5\x0a\x14\x00\x2e\x76\x06\x06\x86\x1f\xff\xc1\xa0\x1e\xc8\x6c\x00\x00"
    "\x50"
    "\x4b\x01\x02\x2d\x03\x2d\x00\x00\x00\x08\x00\x00\x00\x21\x00\x98\x6d\x94\xd3\x61\x00\x00\x00"
    "\xb0"
    "\x00\x00\x00\x05\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x80\x01\x00\x00\x00\x00\x61\x2e"
    "\x6e"
    "\x70\x79\x50\x4b\x01\x02\x2d\x03\x2d\x00\x00\x00\x08\x00\x00\x00\x21\x00\x4c\xab\xe3\xd4\x50"
    "\x00"
    "\x00\x00\x90\x00\x00\x00\x05\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x80\x01\x98\x00\x00"
    "\x00"
    "\x62\x2e\x6e\x70\x79\x50\x4b\x05\x06\x00\x00\x00\x00\x02\x00\x02\x00\x66\x00\x00\x00\x1f\x01"
    "\x00"
    "\x00\x00\x00";

Bytes literal(const char* s, std::size_t n) {
  return Bytes(reinterpret_cast<const std::uint8_t*>(s),
               reinterpret_cast<const std::uint8_t*>(s) + n);
}

void expect_python_arrays(const std::map<std::string, NpyArray>& m) {
  ASSERT_EQ(m.size(), 2u);
  const NpyArray& a = m.at("a");
  EXPECT_EQ(a.shape, (std::vector<std::size_t>{2, 3}));
  EXPECT_EQ(a.values, (std::vector<double>{0.5, -1.25, 3.0, 1e-3, std::ldexp(1.0, 40), -0.0}));
  EXPECT_TRUE(std::signbit(a.values[5]));
  const NpyArray& b = m.at("b");
  EXPECT_EQ(b.shape, (std::vector<std::size_t>{4}));
  EXPECT_EQ(b.values, (std::vector<double>{7, -8, 2147483647.0, -2147483648.0}));
}

TEST(NpzArchive, ReadsArchivesWrittenByPythonZipfile) {
  expect_python_arrays(
      read_npz(spit("python_stored.npz", literal(kPythonStored, sizeof(kPythonStored) - 1))));
  expect_python_arrays(
      read_npz(spit("python_deflated.npz", literal(kPythonDeflated, sizeof(kPythonDeflated) - 1))));
}

TEST(NpzArchive, EveryDtypeStoredAndDeflated) {
  const std::vector<double> f8 = {1.5, -2.25, 1e300, -0.0, 3.0, 4.0};
  const std::vector<float> f4 = {0.1f, -7.5f, 1e30f};
  const std::vector<std::int64_t> i8 = {-(std::int64_t{1} << 53), 42, -1};
  const std::vector<std::int32_t> i4 = {std::numeric_limits<std::int32_t>::min(), 0, 99};
  const std::vector<std::uint8_t> u1 = {0, 128, 255, 7};
  for (bool deflate : {false, true}) {
    const Zip z = make_zip({{"f8.npy", npy("<f8", "(2, 3)", raw(f8)), deflate},
                            {"f4.npy", npy("<f4", "(3,)", raw(f4)), deflate},
                            {"i8.npy", npy("<i8", "(3, 1)", raw(i8)), deflate},
                            {"i4.npy", npy("<i4", "(3,)", raw(i4)), deflate},
                            {"u1.npy", npy("|u1", "(2, 2)", u1), deflate}});
    const auto m = read_npz(spit("dtypes.npz", z.bytes));
    ASSERT_EQ(m.size(), 5u);
    EXPECT_EQ(m.at("f8").shape, (std::vector<std::size_t>{2, 3}));
    EXPECT_EQ(m.at("f8").values, f8);
    EXPECT_EQ(m.at("f4").values, (std::vector<double>{double(0.1f), -7.5, double(1e30f)}));
    EXPECT_EQ(m.at("i8").shape, (std::vector<std::size_t>{3, 1}));
    EXPECT_EQ(m.at("i8").values, (std::vector<double>{-9007199254740992.0, 42, -1}));
    EXPECT_EQ(m.at("i4").values, (std::vector<double>{-2147483648.0, 0, 99}));
    EXPECT_EQ(m.at("u1").values, (std::vector<double>{0, 128, 255, 7}));
  }
}

TEST(NpzArchive, Zip64LocalAndCentralRecords) {
  const std::vector<double> v = {1, 2, 3, 4};
  for (bool deflate : {false, true}) {
    ZipEntry e{"m.npy", npy("<f8", "(2, 2)", raw(v)), deflate, true, true};
    const auto m = read_npz(spit("zip64.npz", make_zip({e}, true).bytes));
    EXPECT_EQ(m.at("m").values, v);
  }
}

TEST(NpzArchive, FortranOrderBecomesCOrder) {
  // C-order matrix [[0, 1, 2], [3, 4, 5]] stored column by column.
  const std::vector<double> col_major = {0, 3, 1, 4, 2, 5};
  // 2 x 3 x 2 array with value 100 i + 10 j + k, column-major.
  std::vector<std::int32_t> cube;
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 2; ++i) cube.push_back(100 * i + 10 * j + k);
  const Zip z = make_zip({{"m.npy", npy("<f8", "(2, 3)", raw(col_major), true)},
                          {"c.npy", npy("<i4", "(2, 3, 2)", raw(cube), true), true}});
  const auto m = read_npz(spit("fortran.npz", z.bytes));
  EXPECT_EQ(m.at("m").values, (std::vector<double>{0, 1, 2, 3, 4, 5}));
  std::vector<double> expected;
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 2; ++k) expected.push_back(100 * i + 10 * j + k);
  EXPECT_EQ(m.at("c").values, expected);
}

TEST(NpzArchive, NpyVersionsShapesAndSkippedEntries) {
  const Zip z = make_zip(
      {{"v1.npy", npy("<f8", "()", raw(std::vector<double>{2.5}), false, 1)},
       {"v2.npy", npy("<i4", "(2,)", raw(std::vector<std::int32_t>{1, 2}), false, 2)},
       {"v3.npy", npy("|u1", "(0, 3)", {}, false, 3)},
       {"py2.npy", npy("<f4", "", raw(std::vector<float>{1, 2}), false, 1,
                       "{\"descr\": \"<f4\", \"shape\": (1L, 2L), \"fortran_order\": False}")},
       {"dir/nested.npy", npy("<f8", "(1,)", raw(std::vector<double>{9}))},
       {"readme.txt", Bytes{'h', 'i'}}});
  const auto m = read_npz(spit("versions.npz", z.bytes));
  ASSERT_EQ(m.size(), 5u);
  EXPECT_TRUE(m.at("v1").shape.empty());
  EXPECT_EQ(m.at("v1").values, std::vector<double>{2.5});
  EXPECT_EQ(m.at("v2").values, (std::vector<double>{1, 2}));
  EXPECT_EQ(m.at("v3").shape, (std::vector<std::size_t>{0, 3}));
  EXPECT_TRUE(m.at("v3").values.empty());
  EXPECT_EQ(m.at("py2").shape, (std::vector<std::size_t>{1, 2}));
  EXPECT_EQ(m.at("dir/nested").values, std::vector<double>{9});

  const fs::path single =
      spit("single.npy", npy("<i8", "(2,)", raw(std::vector<std::int64_t>{-5, 6})));
  EXPECT_EQ(read_npy(single).values, (std::vector<double>{-5, 6}));
}

// Runs `f`, expecting a FileError for `path` whose message contains `what`; returns it.
template <class F>
FileError expect_error(const fs::path& path, const std::string& what, F&& f) {
  try {
    f();
  } catch (const FileError& e) {
    EXPECT_EQ(e.path(), path);
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    return e;
  }
  ADD_FAILURE() << "no FileError containing '" << what << "'";
  return FileError(path, "none");
}

FileError expect_npz_error(const std::string& name, const Bytes& bytes, const std::string& what) {
  const fs::path p = spit(name, bytes);
  return expect_error(p, what, [&] { read_npz(p); });
}

const Bytes kMatrix = npy("<f8", "(2, 2)", raw(std::vector<double>{1, 2, 3, 4}));

TEST(NpzArchive, BadCrcNamesEntryAndOffset) {
  for (bool deflate : {false, true}) {
    ZipEntry e{"world_mat_0.npy", kMatrix, deflate};
    Zip z = make_zip({e});
    poke<std::uint32_t>(z.bytes, z.central_at[0] + 16, crc_of(kMatrix) ^ 1u);
    const FileError err = expect_npz_error("crc.npz", z.bytes, "CRC-32 mismatch");
    EXPECT_NE(err.message().find("world_mat_0.npy"), std::string::npos);
    EXPECT_EQ(err.offset(), z.data_at[0]);
  }
  // A flipped data byte, as a damaged download has it.
  Zip z = make_zip({{"a.npy", kMatrix}});
  z.bytes[z.data_at[0] + kMatrix.size() - 1] ^= 0x40;
  expect_npz_error("flipped.npz", z.bytes, "CRC-32 mismatch");
}

TEST(NpzArchive, SizesPastTheEnd) {
  {
    Zip z = make_zip({{"a.npy", kMatrix}});
    poke<std::uint32_t>(z.bytes, z.central_at[0] + 20, 0x7FFFFFFF);
    poke<std::uint32_t>(z.bytes, z.central_at[0] + 24, 0x7FFFFFFF);
    EXPECT_EQ(expect_npz_error("big.npz", z.bytes, "larger than the file").offset(),
              z.central_at[0]);
  }
  {
    // zip64 sizes: 1 TiB claimed for a file of a few hundred bytes.
    ZipEntry e{"a.npy", kMatrix, false, true, true};
    Zip z = make_zip({e});
    const std::size_t extra = z.central_at[0] + 46 + 5 + 4;
    poke<std::uint64_t>(z.bytes, extra, std::uint64_t{1} << 40);
    poke<std::uint64_t>(z.bytes, extra + 8, std::uint64_t{1} << 40);
    expect_npz_error("zip64_big.npz", z.bytes, "larger than the file");
    poke<std::uint64_t>(z.bytes, extra, kMatrix.size());
    poke<std::uint64_t>(z.bytes, extra + 8, kMatrix.size());
    poke<std::uint64_t>(z.bytes, extra + 16, std::uint64_t{1} << 50);
    expect_npz_error("zip64_offset.npz", z.bytes, "does not hold a local header");
  }
  {
    // Data running into the central directory.
    Zip z = make_zip({{"a.npy", kMatrix}});
    poke<std::uint32_t>(z.bytes, z.central_at[0] + 20,
                        static_cast<std::uint32_t>(kMatrix.size() + 40));
    poke<std::uint32_t>(z.bytes, z.central_at[0] + 24,
                        static_cast<std::uint32_t>(kMatrix.size() + 40));
    expect_npz_error("past_data.npz", z.bytes, "runs past the end");
  }
  {
    Zip z = make_zip({{"a.npy", kMatrix}});
    poke<std::uint32_t>(z.bytes, z.end_at + 16, static_cast<std::uint32_t>(z.bytes.size()));
    expect_npz_error("cd_offset.npz", z.bytes, "lies outside the file");
    z = make_zip({{"a.npy", kMatrix}});
    poke<std::uint16_t>(z.bytes, z.end_at + 8, 5000);
    poke<std::uint16_t>(z.bytes, z.end_at + 10, 5000);
    expect_npz_error("entries.npz", z.bytes, "cannot fit");
  }
  {
    // Deflated entry declaring an absurd ratio, and ones declaring the wrong size.
    ZipEntry e{"a.npy", kMatrix, true};
    Zip z = make_zip({e});
    poke<std::uint32_t>(z.bytes, z.central_at[0] + 24, 0x7FFFFFFF);
    expect_npz_error("ratio.npz", z.bytes, "impossible");
    z = make_zip({e});
    poke<std::uint32_t>(z.bytes, z.central_at[0] + 24,
                        static_cast<std::uint32_t>(kMatrix.size() - 1));
    expect_npz_error("short.npz", z.bytes, "more than the declared");
    z = make_zip({e});
    poke<std::uint32_t>(z.bytes, z.central_at[0] + 24,
                        static_cast<std::uint32_t>(kMatrix.size() + 1));
    expect_npz_error("long.npz", z.bytes, "not the declared");
  }
}

TEST(NpzArchive, OverlappingEntriesAreRejected) {
  // Two directory entries sharing one local entry: a small file that would inflate twice.
  Zip z = make_zip({{"a.npy", kMatrix}, {"b.npy", kMatrix}});
  const std::size_t entry_size = z.central_at[1] - z.central_at[0];
  Bytes second(z.bytes.begin() + static_cast<std::ptrdiff_t>(z.central_at[0]),
               z.bytes.begin() + static_cast<std::ptrdiff_t>(z.central_at[0] + entry_size));
  std::memcpy(z.bytes.data() + z.central_at[1], second.data(), entry_size);
  z.bytes[z.central_at[1] + 46] = 'a';
  expect_npz_error("overlap.npz", z.bytes, "overlaps entry 'a.npy'");
}

TEST(NpzArchive, UnsupportedFeatures) {
  {
    ZipEntry e{"a.npy", kMatrix};
    e.flags = 1;
    expect_npz_error("encrypted.npz", make_zip({e}).bytes, "encrypted");
  }
  {
    Zip z = make_zip({{"a.npy", kMatrix}});
    poke<std::uint16_t>(z.bytes, z.central_at[0] + 10, 12);
    expect_npz_error("bzip2.npz", z.bytes, "unsupported compression method 12");
  }
  for (const char* dtype : {">f8", "<c16", "|b1", "<u2", "<f2", "O"}) {
    Zip z = make_zip({{"a.npy", npy(dtype, "(1,)", Bytes(16, 0))}});
    const FileError e = expect_npz_error("dtype.npz", z.bytes, "unsupported dtype");
    EXPECT_NE(e.message().find("entry 'a.npy'"), std::string::npos);
    ASSERT_TRUE(e.offset().has_value());
    EXPECT_GT(*e.offset(), z.data_at[0]);
    EXPECT_LT(*e.offset(), z.data_at[0] + 64);
  }
  {
    Zip z = make_zip(
        {{"a.npy", npy("", "", {}, false, 1,
                       "{'descr': [('x', '<f8')], 'fortran_order': False, 'shape': (1,), }")}});
    expect_npz_error("structured.npz", z.bytes, "structured dtypes");
  }
}

TEST(NpzArchive, MalformedNpyEntries) {
  const Bytes d4 = raw(std::vector<double>{1, 2, 3, 4});
  struct Case {
    Bytes npy;
    const char* what;
  };
  Bytes bad_magic = kMatrix;
  bad_magic[1] = 'X';
  Bytes bad_version = kMatrix;
  bad_version[6] = 4;
  Bytes long_header = kMatrix;
  poke<std::uint16_t>(long_header, 8, 60000);
  const std::vector<Case> cases = {
      {npy("<f8", "(2, 3)", d4), "truncated array data"},
      {npy("<f8", "(3,)", d4), "unexpected bytes after the array"},
      {npy("<f8", "(2, 2)", d4, false, 1, "{'descr': '<f8', 'shape': (2, 2), }"), "lacks"},
      {npy("<f8", "(2, 2)", d4, false, 1,
           "{'descr': '<f8', 'fortran_order': False, 'shape': (2, 2), 'x': 1}"),
       "unexpected key"},
      {npy("<f8", "(2, 2)", d4, false, 1,
           "{'descr': '<f8', 'fortran_order': Maybe, 'shape': (2, 2), }"),
       "True or False"},
      {npy("<f8", "(2, -2)", d4), "non-negative integer"},
      {npy("<f8", "(99999999999, 99999999999)", d4), "too large"},
      {npy("<f8", "(2, 2)", d4, false, 1,
           "{'descr': '<f8', 'descr': '<f8', 'fortran_order': False, 'shape': (2, 2), }"),
       "duplicate key"},
      {npy("<f8", "(2, 2)", d4, false, 1,
           "{'descr': '<f8', 'fortran_order': False, 'shape': (2, 2)"),
       "expected ',' or '}'"},
      {bad_magic, "bad magic"},
      {bad_version, "unsupported .npy format version 4"},
      {long_header, "runs past the end"},
      {Bytes{0x93, 'N', 'U'}, "truncated .npy header"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    expect_npz_error("malformed.npz", make_zip({{"a.npy", c.npy}}).bytes, c.what);
    expect_npz_error("malformed_deflated.npz", make_zip({{"a.npy", c.npy, true}}).bytes, c.what);
    const fs::path p = spit("malformed.npy", c.npy);
    expect_error(p, c.what, [&] { read_npy(p); });
  }
}

TEST(NpzArchive, CorruptDeflateAndDuplicates) {
  {
    ZipEntry e{"a.npy", kMatrix, true};
    Zip z = make_zip({e});
    // A reserved block type (binary 11) right at the start of the stream.
    z.bytes[z.data_at[0]] = 0x07;
    expect_npz_error("corrupt.npz", z.bytes, "corrupt deflate data");
  }
  {
    ZipEntry e{"a.npy", kMatrix, true};
    Zip z = make_zip({e});
    // Cut the stream short by claiming fewer compressed bytes.
    const std::uint32_t csize = static_cast<std::uint32_t>(z.cd_offset - z.data_at[0]);
    poke<std::uint32_t>(z.bytes, z.central_at[0] + 20, csize - 5);
    expect_npz_error("cut_stream.npz", z.bytes, "ends early");
  }
  expect_npz_error("dup.npz", make_zip({{"a.npy", kMatrix}, {"a.npy", kMatrix}}).bytes,
                   "duplicate entry name");
  {
    Zip z = make_zip({{"a.npy", kMatrix}});
    z.bytes[z.local_at[0] + 30] = 'b';
    expect_npz_error("rename.npz", z.bytes, "local header names a different entry");
  }
}

TEST(NpzArchive, EveryTruncationAndNonArchives) {
  const Zip z = make_zip({{"a.npy", kMatrix}, {"b.npy", kMatrix, true, true, false}});
  ASSERT_EQ(read_npz(spit("whole.npz", z.bytes)).size(), 2u);
  for (std::size_t cut = 0; cut < z.bytes.size(); ++cut) {
    const fs::path p =
        spit("cut.npz", Bytes(z.bytes.begin(), z.bytes.begin() + static_cast<std::ptrdiff_t>(cut)));
    EXPECT_THROW(read_npz(p), FileError) << "cut at " << cut;
  }
  expect_npz_error("empty.npz", {}, "not a zip archive");
  expect_npz_error("text.npz", Bytes(100, 'x'), "not a zip archive");
  const fs::path missing = out_dir() / "missing.npz";
  EXPECT_THROW(read_npz(missing), FileError);
  EXPECT_THROW(read_npy(missing), FileError);
}

TEST(NpzArchive, RandomDamageGivesFileErrorOrData) {
  // Whatever a damaged archive holds, the reader either returns arrays or throws FileError.
  const Zip z =
      make_zip({{"a.npy", kMatrix},
                {"b.npy", npy("<i4", "(3,)", raw(std::vector<std::int32_t>{1, 2, 3})), true},
                {"c.npy", kMatrix, true, true, true}},
               true);
  std::mt19937 rng(17);
  int rejected = 0;
  for (int trial = 0; trial < 1500; ++trial) {
    Bytes bytes = z.bytes;
    const int flips = 1 + trial % 3;
    for (int f = 0; f < flips; ++f) bytes[rng() % bytes.size()] = static_cast<std::uint8_t>(rng());
    const fs::path p = spit("damaged.npz", bytes);
    try {
      read_npz(p);
    } catch (const FileError&) {
      ++rejected;
    }
  }
  EXPECT_GT(rejected, 1000);
}

}  // namespace
}  // namespace ss
