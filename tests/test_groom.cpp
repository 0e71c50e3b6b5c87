// The groom reader: every key of docs/groom.md, the defaults, and one test
// per kind of error, each naming the file and the key path.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "feathers/io/groom.h"

namespace feathers {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

/// The smallest valid groom.
json minimal() {
  return json::parse(R"({"cache": {"obj_sequence": "bird.####.obj"}, "systems": [{}]})");
}

class GroomTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("feathers_groom_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "maps");
    groom_ = (dir_ / "bird.groom.json").string();
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  void write(const std::string& file, const std::string& text) const {
    std::ofstream(file, std::ios::binary | std::ios::trunc) << text;
  }

  /// A 2 x 2 map whose texels hold (value, 2 value, 3 value, 1).
  void write_map(const std::string& name, float value) const {
    const glm::vec4 t(value, 2.0f * value, 3.0f * value, 1.0f);
    TextureMap(2, 2, {t, t, t, t}).save(path(name));
  }

  Groom read(const json& g) const {
    write(groom_, g.dump(2));
    return read_groom(groom_);
  }

  /// Expects "<groom>: <key>: ...<what>...".
  void expect_error(const json& g, const std::string& key, const std::string& what) const {
    expect_text_error(g.dump(2), key, what);
  }
  void expect_text_error(const std::string& text, const std::string& key,
                         const std::string& what) const {
    write(groom_, text);
    try {
      read_groom(groom_);
      ADD_FAILURE() << "read without error; expected " << key << ": " << what << "\n" << text;
    } catch (const InputError& e) {
      const std::string msg = e.what();
      const std::string prefix = groom_ + ": " + (key.empty() ? "" : key + ": ");
      EXPECT_EQ(msg.rfind(prefix, 0), 0u) << "expected the prefix " << prefix << "\n got " << msg;
      EXPECT_NE(msg.find(what), std::string::npos) << "expected " << what << "\n got " << msg;
    }
  }

  fs::path dir_;
  std::string groom_;
};

// -- Values ---------------------------------------------------------------

TEST_F(GroomTest, Defaults) {
  const Groom g = read(minimal());
  EXPECT_EQ(g.path, groom_);
  EXPECT_EQ(g.folder, dir_.string());
  EXPECT_EQ(g.obj_sequence, path("bird.####.obj"));
  EXPECT_EQ(g.rest_obj, "");
  EXPECT_EQ(g.pc2, "");
  EXPECT_EQ(g.rest_frame, 1);
  EXPECT_EQ(g.frames, "");
  EXPECT_EQ(g.header, "");
  EXPECT_EQ(g.width, 640);
  EXPECT_EQ(g.height, 480);
  EXPECT_EQ(g.pixel_aspect, 1.0f);
  EXPECT_EQ(g.pixel_samples, 4);
  EXPECT_EQ(g.shading_rate, 1.0f);
  EXPECT_EQ(g.display.file, "NAME.####.tif");
  EXPECT_EQ(g.display.driver, "tiff");
  EXPECT_EQ(g.display.mode, "rgba");
  EXPECT_EQ(g.display.quantize, DisplaySettings::Quantize::k8Bit);
  EXPECT_EQ(g.display.gamma, 2.2f);
  EXPECT_EQ(g.camera_position, glm::vec3(0.0f, 0.0f, -10.0f));
  EXPECT_EQ(g.camera_look_at, glm::vec3(0.0f));
  EXPECT_EQ(g.camera_up, glm::vec3(0.0f, 1.0f, 0.0f));
  EXPECT_EQ(g.fov, 35.0f);
  ASSERT_EQ(g.lights.size(), 2u);
  EXPECT_EQ(g.lights[0].type, "distant");
  EXPECT_EQ(g.lights[0].from, glm::vec3(0.0f, 10.0f, -10.0f));
  EXPECT_EQ(g.lights[0].to, glm::vec3(0.0f));
  EXPECT_EQ(g.lights[0].color, glm::vec3(1.0f));
  EXPECT_EQ(g.lights[0].intensity, 1.0f);
  EXPECT_EQ(g.lights[1].type, "ambient");
  EXPECT_EQ(g.lights[1].color, glm::vec3(1.0f));
  EXPECT_EQ(g.lights[1].intensity, 0.2f);
  EXPECT_TRUE(g.skin);
  EXPECT_EQ(g.skin_color, glm::vec3(0.3f, 0.25f, 0.2f));
  EXPECT_EQ(g.skin_surface, "feather_skin");
  EXPECT_EQ(g.feather_surface, "feather");
  EXPECT_EQ(g.shading_mode, "rsl");
  EXPECT_FALSE(g.shadows.enabled);
  EXPECT_EQ(g.lights[0].name, "light0");
  EXPECT_EQ(g.name, "feathers");
  EXPECT_EQ(g.group_size, 200);
  EXPECT_EQ(g.feathers_per_procedural, 1);

  ASSERT_EQ(g.systems.size(), 1u);
  const FeatherSystem& s = g.systems[0];
  EXPECT_EQ(s.name, "system0");
  EXPECT_EQ(s.seed, 1u);
  EXPECT_EQ(s.region, nullptr);
  auto expect_constant = [](const Attribute& a, float v, const char* what) {
    EXPECT_FALSE(a.is_map()) << what;
    EXPECT_EQ(a.constant, v) << what;
    EXPECT_EQ(a.at({0.3f, 0.7f}), v) << what;
  };
  expect_constant(s.density, 1.0f, "density");
  EXPECT_EQ(s.spacing_factor, 0.5f);
  EXPECT_TRUE(s.follicles.empty());
  EXPECT_EQ(s.max_follicles, 2000000);
  expect_constant(s.length, 1.0f, "length");
  expect_constant(s.inclination, 20.0f, "inclination");
  expect_constant(s.polar, 0.0f, "polar");
  expect_constant(s.roll, 0.0f, "roll");
  expect_constant(s.curvature, 10.0f, "curvature");
  expect_constant(s.stiffness, 0.9f, "stiffness");
  expect_constant(s.barbs, 60.0f, "barbs");
  expect_constant(s.barb_width_root, 0.004f, "barb_width_root");
  expect_constant(s.barb_width_tip, 0.0015f, "barb_width_tip");
  expect_constant(s.rachis_width_root, 0.02f, "rachis_width_root");
  expect_constant(s.rachis_width_tip, 0.005f, "rachis_width_tip");
  EXPECT_FALSE(s.color.is_map());
  EXPECT_EQ(s.color.constant, glm::vec3(1.0f));
  const VaneShape d;
  EXPECT_EQ(s.vane.count, 4);
  EXPECT_EQ(s.vane.t, d.t);
  EXPECT_EQ(s.vane.length, d.length);
  EXPECT_EQ(s.vane.angle, d.angle);
  EXPECT_EQ(s.vane.curl, d.curl);
  EXPECT_EQ(s.vane.lift, d.lift);
  EXPECT_EQ(s.vane.side_scale, d.side_scale);
  EXPECT_TRUE(s.ribbons);
  EXPECT_EQ(s.lod, 1.0f);
  EXPECT_EQ(s.pattern, "");
  EXPECT_EQ(s.pattern_variations, 4);
}

TEST_F(GroomTest, EveryKey) {
  write_map("maps/a.exr", 0.25f);
  write_map("maps/colour.exr", 0.125f);
  write_map("maps/region.exr", 1.0f);
  write(path("header.rib"), "WorldBegin\n");
  const json g = json::parse(R"({
    "version": 1,
    "cache": {"rest": "cache/bird.obj", "pc2": "/abs/bird.pc2"},
    "rest_frame": 12,
    "frames": "1-24x2, 30",
    "name": "robin",
    "header": "header.rib",
    "format": [320, 240, 1.5],
    "pixel_samples": 6,
    "shading_rate": 0.5,
    "display": "out/NAME.####.exr",
    "camera": {"position": [1, 2, 3], "look_at": [0, 1, 0], "up": [0, 0, 1], "fov": 50},
    "lights": [
      {"type": "point", "from": [5, 5, 5], "to": [1, 1, 1], "color": [1, 0.5, 0.25], "intensity": 20},
      {"type": "ambient", "intensity": 0.05},
      {}
    ],
    "skin": {"render": false, "color": [0.5, 0.4, 0.3], "surface": "skin_shader"},
    "feather_surface": "feather",
    "group_size": 50,
    "feathers_per_procedural": 8,
    "systems": [
      {
        "name": "wing",
        "seed": 18446744073709551615,
        "region": "maps/region.exr",
        "density": {"map": "maps/a.exr", "channel": "g", "scale": 2, "offset": 0.1},
        "spacing": 0.75,
        "follicles": [[0.25, 0.5], [0.75, 1.0]],
        "max_follicles": 1000,
        "length": {"map": "./maps/a.exr"},
        "inclination": {"map": "maps/../maps/a.exr", "channel": "b", "scale": 10, "offset": -5},
        "polar": 45,
        "roll": -10,
        "curvature": -30,
        "stiffness": 0.9,
        "barbs": 120,
        "barb_width": [0.003, {"map": "maps/a.exr", "channel": "a", "scale": 0.001}],
        "rachis_width": [{"map": "maps/a.exr", "offset": 0.01}, 0.002],
        "color": {"map": "maps/colour.exr", "scale": 4},
        "vane": {
          "t": [0.1, 0.3, 0.5, 0.9, 1.0],
          "length": [0.1, 0.2, 0.3, 0.2, 0.05],
          "angle": [80, 60, 45, 30, 10],
          "curl": [30, 25, 20, 10, 0],
          "lift": [5, 4, 3, 2, 1],
          "side_scale": [0.6, 1.2]
        },
        "ribbons": false,
        "lod": 2,
        "pattern": "clonal_mosaic"
      },
      {"name": "body", "seed": 0, "color": [0.2, 0.3, 0.4]}
    ]
  })");
  const Groom r = read(g);
  EXPECT_EQ(r.obj_sequence, "");
  EXPECT_EQ(r.rest_obj, path("cache/bird.obj"));
  EXPECT_EQ(r.pc2, "/abs/bird.pc2");
  EXPECT_EQ(r.rest_frame, 12);
  EXPECT_EQ(r.frames, "1-24x2, 30");
  EXPECT_EQ(r.name, "robin");
  EXPECT_EQ(r.header, path("header.rib"));
  EXPECT_EQ(r.width, 320);
  EXPECT_EQ(r.height, 240);
  EXPECT_EQ(r.pixel_aspect, 1.5f);
  EXPECT_EQ(r.pixel_samples, 6);
  EXPECT_EQ(r.shading_rate, 0.5f);
  EXPECT_EQ(r.display.file, "out/NAME.####.exr");
  EXPECT_EQ(r.display.driver, "tiff") << "the string form names the file only";
  EXPECT_EQ(r.display.mode, "rgba");
  EXPECT_EQ(r.display.quantize, DisplaySettings::Quantize::k8Bit);
  EXPECT_EQ(r.display.gamma, 2.2f);
  EXPECT_EQ(r.camera_position, glm::vec3(1.0f, 2.0f, 3.0f));
  EXPECT_EQ(r.camera_look_at, glm::vec3(0.0f, 1.0f, 0.0f));
  EXPECT_EQ(r.camera_up, glm::vec3(0.0f, 0.0f, 1.0f));
  EXPECT_EQ(r.fov, 50.0f);
  ASSERT_EQ(r.lights.size(), 3u);
  EXPECT_EQ(r.lights[0].type, "point");
  EXPECT_EQ(r.lights[0].from, glm::vec3(5.0f));
  EXPECT_EQ(r.lights[0].to, glm::vec3(1.0f));
  EXPECT_EQ(r.lights[0].color, glm::vec3(1.0f, 0.5f, 0.25f));
  EXPECT_EQ(r.lights[0].intensity, 20.0f);
  EXPECT_EQ(r.lights[1].type, "ambient");
  EXPECT_EQ(r.lights[1].intensity, 0.05f);
  EXPECT_EQ(r.lights[2].type, "distant");  // every light key has a default
  EXPECT_EQ(r.lights[2].from, glm::vec3(0.0f, 10.0f, -10.0f));
  EXPECT_EQ(r.lights[2].intensity, 1.0f);
  EXPECT_FALSE(r.skin);
  EXPECT_EQ(r.skin_color, glm::vec3(0.5f, 0.4f, 0.3f));
  EXPECT_EQ(r.skin_surface, "skin_shader");
  EXPECT_EQ(r.feather_surface, "feather");
  EXPECT_EQ(r.group_size, 50);
  EXPECT_EQ(r.feathers_per_procedural, 8);

  ASSERT_EQ(r.systems.size(), 2u);
  const FeatherSystem& s = r.systems[0];
  EXPECT_EQ(s.name, "wing");
  EXPECT_EQ(s.seed, 18446744073709551615u);
  ASSERT_NE(s.region, nullptr);
  EXPECT_EQ(s.region->sample({0.5f, 0.5f}).r, 1.0f);
  EXPECT_EQ(s.region->name(), path("maps/region.exr"));
  const glm::vec2 uv(0.3f, 0.6f);
  ASSERT_TRUE(s.density.is_map());
  EXPECT_EQ(s.density.channel, 1);
  EXPECT_EQ(s.density.scale, 2.0f);
  EXPECT_EQ(s.density.offset, 0.1f);
  EXPECT_FLOAT_EQ(s.density.at(uv), 0.5f * 2.0f + 0.1f);
  EXPECT_EQ(s.spacing_factor, 0.75f);
  ASSERT_EQ(s.follicles.size(), 2u);
  EXPECT_EQ(s.follicles[0], glm::vec2(0.25f, 0.5f));
  EXPECT_EQ(s.follicles[1], glm::vec2(0.75f, 1.0f));
  EXPECT_EQ(s.max_follicles, 1000);
  ASSERT_TRUE(s.length.is_map());
  EXPECT_EQ(s.length.channel, 0);
  EXPECT_EQ(s.length.scale, 1.0f);
  EXPECT_EQ(s.length.offset, 0.0f);
  EXPECT_FLOAT_EQ(s.length.at(uv), 0.25f);
  ASSERT_TRUE(s.inclination.is_map());
  EXPECT_EQ(s.inclination.channel, 2);
  EXPECT_FLOAT_EQ(s.inclination.at(uv), 0.75f * 10.0f - 5.0f);
  // One file, however it is spelt, is read once and shared.
  EXPECT_EQ(s.density.map, s.length.map);
  EXPECT_EQ(s.density.map, s.inclination.map);
  EXPECT_EQ(s.density.map, s.barb_width_tip.map);
  EXPECT_EQ(s.density.map, s.rachis_width_root.map);
  EXPECT_NE(s.density.map, s.region);
  EXPECT_EQ(s.polar.constant, 45.0f);
  EXPECT_EQ(s.roll.constant, -10.0f);
  EXPECT_EQ(s.curvature.constant, -30.0f);
  EXPECT_EQ(s.stiffness.constant, 0.9f);
  EXPECT_EQ(s.barbs.constant, 120.0f);
  EXPECT_FALSE(s.barb_width_root.is_map());
  EXPECT_EQ(s.barb_width_root.constant, 0.003f);
  ASSERT_TRUE(s.barb_width_tip.is_map());
  EXPECT_EQ(s.barb_width_tip.channel, 3);
  EXPECT_FLOAT_EQ(s.barb_width_tip.at(uv), 0.001f);
  ASSERT_TRUE(s.rachis_width_root.is_map());
  EXPECT_FLOAT_EQ(s.rachis_width_root.at(uv), 0.25f + 0.01f);
  EXPECT_EQ(s.rachis_width_tip.constant, 0.002f);
  ASSERT_TRUE(s.color.is_map());
  EXPECT_EQ(s.color.scale, 4.0f);
  EXPECT_EQ(s.color.at(uv), glm::vec3(0.5f, 1.0f, 1.5f));
  EXPECT_EQ(s.vane.count, 5);
  const std::array<float, 8> t{0.1f, 0.3f, 0.5f, 0.9f, 1.0f, 0.0f, 0.0f, 0.0f};
  const std::array<float, 8> length{0.1f, 0.2f, 0.3f, 0.2f, 0.05f, 0.0f, 0.0f, 0.0f};
  const std::array<float, 8> angle{80.0f, 60.0f, 45.0f, 30.0f, 10.0f, 0.0f, 0.0f, 0.0f};
  const std::array<float, 8> curl{30.0f, 25.0f, 20.0f, 10.0f, 0.0f, 0.0f, 0.0f, 0.0f};
  const std::array<float, 8> lift{5.0f, 4.0f, 3.0f, 2.0f, 1.0f, 0.0f, 0.0f, 0.0f};
  EXPECT_EQ(s.vane.t, t);
  EXPECT_EQ(s.vane.length, length);
  EXPECT_EQ(s.vane.angle, angle);
  EXPECT_EQ(s.vane.curl, curl);
  EXPECT_EQ(s.vane.lift, lift);
  EXPECT_EQ(s.vane.side_scale, (std::array<float, 2>{0.6f, 1.2f}));
  EXPECT_FALSE(s.ribbons);
  EXPECT_EQ(s.lod, 2.0f);
  EXPECT_EQ(s.pattern, "clonal_mosaic");

  const FeatherSystem& b = r.systems[1];
  EXPECT_EQ(b.name, "body");
  EXPECT_EQ(b.seed, 0u);
  EXPECT_EQ(b.color.constant, glm::vec3(0.2f, 0.3f, 0.4f));
  EXPECT_FALSE(b.length.is_map());
}

TEST_F(GroomTest, DisplayObject) {
  json g = minimal();
  g["display"] = {{"file", "out/NAME.####.exr"},
                  {"driver", "openexr"},
                  {"mode", "rgbaz"},
                  {"quantize", "float"},
                  {"gamma", 1}};
  Groom r = read(g);
  EXPECT_EQ(r.display.file, "out/NAME.####.exr");
  EXPECT_EQ(r.display.driver, "openexr");
  EXPECT_EQ(r.display.mode, "rgbaz");
  EXPECT_EQ(r.display.quantize, DisplaySettings::Quantize::kFloat);
  EXPECT_EQ(r.display.gamma, 1.0f);

  // Every key has its default; 16 is taken, as a whole float too.
  g["display"] = {{"quantize", 16.0}};
  r = read(g);
  EXPECT_EQ(r.display.file, "NAME.####.tif");
  EXPECT_EQ(r.display.driver, "tiff");
  EXPECT_EQ(r.display.mode, "rgba");
  EXPECT_EQ(r.display.quantize, DisplaySettings::Quantize::k16Bit);
  EXPECT_EQ(r.display.gamma, 2.2f);
  g["display"] = json::object();
  r = read(g);
  EXPECT_EQ(r.display.file, "NAME.####.tif");
  EXPECT_EQ(r.display.quantize, DisplaySettings::Quantize::k8Bit);

  for (const char* mode : {"rgb", "rgba", "rgbz", "rgbaz", "a", "z", "az"}) {
    g["display"] = {{"mode", mode}, {"quantize", 8}, {"gamma", 1.8}};
    r = read(g);
    EXPECT_EQ(r.display.mode, mode);
    EXPECT_EQ(r.display.quantize, DisplaySettings::Quantize::k8Bit);
    EXPECT_EQ(r.display.gamma, 1.8f);
  }
}

TEST_F(GroomTest, DefaultSystemNamesCountFromZero) {
  json g = minimal();
  g["systems"] = json::array({json::object(), json::object(), {{"name", "tail"}}});
  const Groom r = read(g);
  EXPECT_EQ(r.systems[0].name, "system0");
  EXPECT_EQ(r.systems[1].name, "system1");
  EXPECT_EQ(r.systems[2].name, "tail");
}

TEST_F(GroomTest, ObjSequencePatternsAreKept) {
  for (const char* pattern : {"bird.####.obj", "bird.#.obj", "bird.%04d.obj", "bird.%d.obj"}) {
    json g = minimal();
    g["cache"]["obj_sequence"] = std::string("cache/") + pattern;
    EXPECT_EQ(read(g).obj_sequence, path(std::string("cache/") + pattern));
  }
}

TEST_F(GroomTest, AbsolutePathsAreKept) {
  json g = minimal();
  g["cache"]["obj_sequence"] = "/data/bird.####.obj";
  EXPECT_EQ(read(g).obj_sequence, "/data/bird.####.obj");
}

TEST_F(GroomTest, GroomInTheWorkingFolder) {
  const fs::path before = fs::current_path();
  fs::current_path(dir_);
  write_map("maps/a.exr", 0.5f);
  json g = minimal();
  g["systems"][0]["length"] = {{"map", "maps/a.exr"}};
  write("bird.groom.json", g.dump());
  Groom r;
  try {
    r = read_groom("bird.groom.json");
  } catch (...) {
    fs::current_path(before);
    throw;
  }
  fs::current_path(before);
  EXPECT_EQ(r.path, "bird.groom.json");
  EXPECT_EQ(r.folder, ".");
  EXPECT_EQ(r.obj_sequence, "bird.####.obj");
  EXPECT_EQ(r.systems[0].length.map->name(), "maps/a.exr");
}

TEST_F(GroomTest, LightsCanBeEmpty) {
  json g = minimal();
  g["lights"] = json::array();
  EXPECT_TRUE(read(g).lights.empty());
}

TEST_F(GroomTest, IntegersMayBeWrittenAsWholeFloats) {
  json g = minimal();
  g["pixel_samples"] = 8.0;
  g["systems"][0]["seed"] = 3.0;
  const Groom r = read(g);
  EXPECT_EQ(r.pixel_samples, 8);
  EXPECT_EQ(r.systems[0].seed, 3u);
}

TEST_F(GroomTest, VaneArraysWithoutTTakeFourEntries) {
  json g = minimal();
  g["systems"][0]["vane"] = {{"length", {0.1, 0.2, 0.3, 0.4}}};
  const Groom r = read(g);
  EXPECT_EQ(r.systems[0].vane.count, 4);
  EXPECT_EQ(r.systems[0].vane.length[3], 0.4f);
  EXPECT_EQ(r.systems[0].vane.angle, VaneShape{}.angle);
}

TEST_F(GroomTest, VaneWithTwoAndEightControlBarbs) {
  for (int n : {2, 8}) {
    json t = json::array(), a = json::array();
    for (int i = 0; i < n; ++i) {
      t.push_back(double(i + 1) / n);
      a.push_back(i);
    }
    json g = minimal();
    g["systems"][0]["vane"] = {{"t", t}, {"length", a}, {"angle", a}, {"curl", a}, {"lift", a}};
    const Groom r = read(g);
    EXPECT_EQ(r.systems[0].vane.count, n);
    EXPECT_EQ(r.systems[0].vane.t[std::size_t(n - 1)], 1.0f);
    EXPECT_EQ(r.systems[0].vane.lift[std::size_t(n - 1)], float(n - 1));
  }
}

// -- Errors ---------------------------------------------------------------

TEST_F(GroomTest, MissingGroomFile) {
  try {
    read_groom(path("absent.groom.json"));
    FAIL() << "read";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), path("absent.groom.json") + ": no such file");
  }
}

TEST_F(GroomTest, GroomLargerThanTheLimitIsRefusedBeforeReading) {
  // The default limit is 64 MiB; FEATHERS_MAX_GROOM_BYTES lowers it here.
  const std::string text = "{\"systems\": []}";
  ASSERT_EQ(::setenv("FEATHERS_MAX_GROOM_BYTES", "8", 1), 0);
  expect_text_error(text, "",
                    "15 bytes, more than the limit of 8 for a groom (raise it with "
                    "FEATHERS_MAX_GROOM_BYTES)");
  ASSERT_EQ(::setenv("FEATHERS_MAX_GROOM_BYTES", "-3", 1), 0);
  try {
    write(path("g.json"), text);
    read_groom(path("g.json"));
    ADD_FAILURE() << "read";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "FEATHERS_MAX_GROOM_BYTES=-3: expected a positive integer");
  }
  ASSERT_EQ(::unsetenv("FEATHERS_MAX_GROOM_BYTES"), 0);
}

TEST_F(GroomTest, MalformedJsonGivesThePosition) {
  expect_text_error("{\n  \"cache\": {\"obj_sequence\": \"a.#.obj\"},\n  \"systems\": [{}],\n}\n",
                    "", "invalid JSON (byte 62): parse error at line 4, column 1");
  expect_text_error("{\"systems\": [1, 2", "",
                    "invalid JSON (byte 18): parse error at line 1, column 18");
  expect_text_error("", "", "invalid JSON (byte 1)");
  expect_text_error("{\"name\": \"robin\"} trailing", "",
                    "(byte 21): parse error at line 1, column 21");
}

TEST_F(GroomTest, TopLevelMustBeAnObject) {
  expect_text_error("[1, 2]", "", "expected a JSON object at the top level, got an array");
}

TEST_F(GroomTest, DuplicateKeys) {
  expect_text_error(
      R"({"cache": {"obj_sequence": "a.#.obj"}, "systems": [{}], "name": "a", "name": "b"})",
      "name", "duplicate key");
  expect_text_error(
      R"({"cache": {"obj_sequence": "a.#.obj"}, "systems": [{}, {"vane": {"t": [0, 1], "t": [0, 1]}}]})",
      "systems[1].vane.t", "duplicate key");
  expect_text_error(
      R"({"cache": {"obj_sequence": "a.#.obj"}, "lights": [[], {"type": "point", "type": "ambient"}], "systems": [{}]})",
      "lights[1].type", "duplicate key");
}

TEST_F(GroomTest, UnknownKeyAtEveryLevel) {
  write_map("maps/a.exr", 0.5f);
  auto with = [](auto edit) {
    json g = minimal();
    edit(g);
    return g;
  };
  expect_error(with([](json& g) { g["colour"] = 1; }), "colour", "unknown key");
  expect_error(with([](json& g) { g["cache"]["sequence"] = "x"; }), "cache.sequence",
               "unknown key");
  expect_error(with([](json& g) {
                 g["camera"] = {{"lookat", {0, 0, 0}}};
               }),
               "camera.lookat", "unknown key (did you mean \"look_at\"?)");
  expect_error(with([](json& g) {
                 g["lights"] = {json::object(), {{"colour", {1, 1, 1}}}};
               }),
               "lights[1].colour", "unknown key (did you mean \"color\"?)");
  expect_error(with([](json& g) {
                 g["skin"] = {{"shader", "matte"}};
               }),
               "skin.shader", "unknown key");
  expect_error(with([](json& g) {
                 g["display"] = {{"gama", 1}};
               }),
               "display.gama", "unknown key (did you mean \"gamma\"?)");
  expect_error(with([](json& g) {
                 g["display"] = {{"quantise", 16}};
               }),
               "display.quantise", "unknown key (did you mean \"quantize\"?)");
  expect_error(with([](json& g) { g["systems"][0]["lenght"] = 1; }), "systems[0].lenght",
               "unknown key (did you mean \"length\"?)");
  expect_error(with([](json& g) {
                 g["systems"][0]["vane"] = {{"curll", {1, 2, 3, 4}}};
               }),
               "systems[0].vane.curll", "unknown key (did you mean \"curl\"?)");
  expect_error(with([](json& g) {
                 g["systems"][0]["length"] = {{"map", "maps/a.exr"}, {"chanel", "g"}};
               }),
               "systems[0].length.chanel", "unknown key (did you mean \"channel\"?)");
  expect_error(with([](json& g) {
                 g["systems"][0]["color"] = {{"map", "maps/a.exr"}, {"channel", "g"}};
               }),
               "systems[0].color.channel", "unknown key");
  expect_error(with([](json& g) {
                 g["systems"][0]["barb_width"] = {0.1, {{"map", "maps/a.exr"}, {"offest", 1}}};
               }),
               "systems[0].barb_width[1].offest", "unknown key (did you mean \"offset\"?)");
  expect_error(with([](json& g) {
                 g["systems"].push_back({{"xyzzy", 1}});
               }),
               "systems[1].xyzzy", "unknown key");
}

TEST_F(GroomTest, Solvers) {
  const Groom d = read(minimal());
  EXPECT_TRUE(d.solvers.barbs);
  EXPECT_FALSE(d.solvers.interpenetration);
  EXPECT_TRUE(d.solvers.coherence);
  EXPECT_FALSE(d.solvers.slide);
  EXPECT_FALSE(d.solvers.dynamics.enabled);
  json g = minimal();
  g["solvers"] = json::parse(R"({
    "barbs": {"enabled": false, "offset": 0.05},
    "interpenetration": {"enabled": true, "gap": 0.002, "iterations": 12, "sheet_barbs": 20,
                         "max_lift": 0.25, "max_barb_turn": 40},
    "coherence": {"enabled": false, "max_turn": 30},
    "slide": {"enabled": true},
    "dynamics": {"enabled": true, "particles": 5, "substeps": 4, "damping": 0.2,
                 "gravity": [0, -1, 0], "frame_rate": 30, "seed": 7, "preroll": 3,
                 "wind": {"direction": [0, 0, 1], "strength": 2, "turbulence": 0.5}}})");
  const Groom r = read(g);
  EXPECT_FALSE(r.solvers.barbs);
  EXPECT_FLOAT_EQ(r.solvers.skin_offset, 0.05f);
  EXPECT_TRUE(r.solvers.interpenetration);
  EXPECT_FLOAT_EQ(r.solvers.interpenetration_gap, 0.002f);
  EXPECT_EQ(r.solvers.interpenetration_iterations, 12);
  EXPECT_EQ(r.solvers.interpenetration_sheet_barbs, 20);
  EXPECT_FLOAT_EQ(r.solvers.interpenetration_max_lift, 0.25f);
  EXPECT_FLOAT_EQ(r.solvers.interpenetration_max_barb_turn, 40.0f);
  EXPECT_TRUE(std::isinf(d.solvers.interpenetration_max_lift)) << "no cap by default";
  EXPECT_TRUE(std::isinf(d.solvers.interpenetration_max_barb_turn));
  EXPECT_FALSE(r.solvers.coherence);
  EXPECT_FLOAT_EQ(r.solvers.max_turn, 30.0f);
  EXPECT_TRUE(r.solvers.slide);
  EXPECT_TRUE(r.solvers.dynamics.enabled);
  EXPECT_EQ(r.solvers.dynamics.particles, 5);
  EXPECT_EQ(r.solvers.dynamics.substeps, 4);
  EXPECT_FLOAT_EQ(r.solvers.dynamics.damping, 0.2f);
  EXPECT_EQ(r.solvers.dynamics.gravity, glm::vec3(0, -1, 0));
  EXPECT_FLOAT_EQ(r.solvers.dynamics.frame_rate, 30.0f);
  EXPECT_EQ(r.solvers.dynamics.seed, 7u);
  EXPECT_EQ(r.solvers.preroll, 3);
  EXPECT_EQ(r.solvers.dynamics.wind_direction, glm::vec3(0, 0, 1));
  EXPECT_FLOAT_EQ(r.solvers.dynamics.wind_strength, 2.0f);
  EXPECT_FLOAT_EQ(r.solvers.dynamics.wind_turbulence, 0.5f);

  auto with = [](const char* solvers) {
    json x = minimal();
    x["solvers"] = json::parse(solvers);
    return x;
  };
  expect_error(with(R"({"slide": {"enable": true}})"), "solvers.slide.enable",
               "unknown key (did you mean \"enabled\"?)");
  expect_error(with(R"({"slide": {"enabled": 1}})"), "solvers.slide.enabled", "expected true or false");
  expect_error(with(R"({"slide": true})"), "solvers.slide", "object");
  expect_error(with(R"({"slid": {}})"), "solvers.slid", "unknown key");
  expect_error(with(R"({"coherence": {"max_turn": 200}})"), "solvers.coherence.max_turn", "");
  expect_error(with(R"({"interpenetration": {"sheet_barbs": 1}})"),
               "solvers.interpenetration.sheet_barbs", "");
  expect_error(with(R"({"interpenetration": {"sheet_barbs": 65}})"),
               "solvers.interpenetration.sheet_barbs", "");
  expect_error(with(R"({"interpenetration": {"max_lift": -0.1}})"),
               "solvers.interpenetration.max_lift", "");
  expect_error(with(R"({"interpenetration": {"max_barb_turn": 181}})"),
               "solvers.interpenetration.max_barb_turn", "");
}

TEST_F(GroomTest, BareSkinAndLayers) {
  write_map("maps/bare.exr", 1.0f);
  write_map("maps/a.exr", 0.25f);
  json g = minimal();
  EXPECT_EQ(read(g).bare, nullptr);
  EXPECT_EQ(read(g).systems[0].layer.at({0.5f, 0.5f}), 0.0f);
  g["bare"] = "maps/bare.exr";
  g["systems"][0]["layer"] = {{"map", "maps/a.exr"}, {"scale", 8}};
  g["systems"].push_back({{"name", "second"}, {"layer", -2}});
  const Groom r = read(g);
  ASSERT_NE(r.bare, nullptr);
  EXPECT_EQ(r.bare->name(), path("maps/bare.exr"));
  // Every system holds the groom's bare map: none grows there.
  for (const FeatherSystem& s : r.systems) EXPECT_EQ(s.bare, r.bare);
  EXPECT_FLOAT_EQ(r.systems[0].layer.at({0.5f, 0.5f}), 2.0f);
  EXPECT_FLOAT_EQ(r.systems[1].layer.at({0.5f, 0.5f}), -2.0f);
  g["bare"] = 1;
  expect_error(g, "bare", "expected a string (an OpenEXR file)");
  g["bare"] = "maps/absent.exr";
  expect_error(g, "bare", path("maps/absent.exr") + ": no such file");
  g = minimal();
  g["systems"][0]["layer"] = 2e6;
  expect_error(g, "systems[0].layer", "");
}

TEST_F(GroomTest, VersionIsCheckedFirst) {
  json g = minimal();
  g["version"] = 2;
  g["new_key"] = true;
  expect_error(g, "version", "groom version 2 is not supported (only 1 is read)");
  g["version"] = "1";
  expect_error(g, "version", "expected an integer, got a string");
}

TEST_F(GroomTest, WrongTypes) {
  struct Case {
    const char* pointer;  // JSON pointer of the value to set
    json value;
    const char* key;
    const char* what;
  };
  const Case cases[] = {
      {"/rest_frame", 1.5, "rest_frame", "expected an integer, got 1.5"},
      {"/rest_frame", "1", "rest_frame", "expected an integer, got a string"},
      {"/frames", 24, "frames", "expected a string, got an integer"},
      {"/name", 3, "name", "expected a string"},
      {"/header", false, "header", "expected a string, got a boolean"},
      {"/format", "640x480", "format",
       "expected [width, height] or [width, height, pixel_aspect], got a string"},
      {"/format", {640}, "format", "got 1 entries"},
      {"/format", {640.5, 480}, "format[0]", "expected an integer, got 640.5"},
      {"/format", {640, 480, "1"}, "format[2]", "expected a number, got a string"},
      {"/pixel_samples", true, "pixel_samples", "expected an integer, got a boolean"},
      {"/shading_rate", "1", "shading_rate", "expected a number, got a string"},
      {"/display", nullptr, "display", "expected a file name or a display object, got null"},
      {"/display", {"a.tif"}, "display", "expected a file name or a display object, got an array"},
      {"/display", "", "display", "must not be empty"},
      {"/display", {{"file", 1}}, "display.file", "expected a string, got an integer"},
      {"/display", {{"file", ""}}, "display.file", "must not be empty"},
      {"/display", {{"driver", ""}}, "display.driver", "must not be empty"},
      {"/display", {{"driver", true}}, "display.driver", "expected a string, got a boolean"},
      {"/display",
       {{"mode", "rgbaa"}},
       "display.mode",
       "expected \"rgb\", \"rgba\", \"rgbz\", \"rgbaz\", \"a\", \"z\" or \"az\", got \"rgbaa\""},
      {"/display", {{"mode", ""}}, "display.mode", "got \"\""},
      {"/display", {{"mode", 4}}, "display.mode", "expected a string, got an integer"},
      {"/display", {{"quantize", 12}}, "display.quantize", "expected 8, 16 or \"float\", got 12"},
      {"/display", {{"quantize", 8.5}}, "display.quantize", "expected 8, 16 or \"float\", got 8.5"},
      {"/display",
       {{"quantize", "half"}},
       "display.quantize",
       "expected 8, 16 or \"float\", got \"half\""},
      {"/display",
       {{"quantize", true}},
       "display.quantize",
       "expected 8, 16 or \"float\", got a boolean"},
      {"/display", {{"gamma", "2.2"}}, "display.gamma", "expected a number, got a string"},
      {"/display", {{"gamma", 0}}, "display.gamma", "must be > 0, got 0"},
      {"/display", {{"gamma", -1}}, "display.gamma", "must be > 0, got -1"},
      {"/camera", json::array(), "camera", "expected an object, got an array"},
      {"/camera", {{"position", {0, 0}}}, "camera.position", "expected [x, y, z], got 2 entries"},
      {"/camera", {{"up", {0, "1", 0}}}, "camera.up[1]", "expected a number, got a string"},
      {"/camera", {{"fov", "wide"}}, "camera.fov", "expected a number"},
      {"/lights", json::object(), "lights", "expected an array, got an object"},
      {"/lights", {"sun"}, "lights[0]", "expected an object, got a string"},
      {"/lights",
       {{{"type", "area"}}},
       "lights[0].type",
       "expected \"distant\", \"spot\", \"point\" or \"ambient\", got \"area\""},
      {"/lights", {{{"color", "red"}}}, "lights[0].color", "expected [r, g, b]"},
      {"/lights", {{{"intensity", {1}}}}, "lights[0].intensity", "expected a number, got an array"},
      {"/skin", true, "skin", "expected an object"},
      {"/skin", {{"render", "yes"}}, "skin.render", "expected true or false, got a string"},
      {"/feather_surface", 1, "feather_surface", "expected a string"},
      {"/group_size", "200", "group_size", "expected an integer"},
      {"/feathers_per_procedural", 1.25, "feathers_per_procedural", "expected an integer"},
      {"/systems", json::object(), "systems", "expected an array, got an object"},
      {"/systems/0", 1, "systems[0]", "expected an object, got an integer"},
      {"/systems/0/name", 1, "systems[0].name", "expected a string"},
      {"/systems/0/seed", 1.5, "systems[0].seed", "expected an integer, got 1.5"},
      {"/systems/0/seed", "1", "systems[0].seed", "expected an integer"},
      {"/systems/0/region", 1, "systems[0].region",
       "expected a string (an OpenEXR file), got an integer"},
      {"/systems/0/density", "1", "systems[0].density",
       "expected a number or a map object, got a string"},
      {"/systems/0/inclination",
       {20},
       "systems[0].inclination",
       "expected a number or a map object, got an array"},
      {"/systems/0/density",
       {{"map", 3}},
       "systems[0].density.map",
       "expected a string, got an integer"},
      {"/systems/0/density", {{"channel", "r"}}, "systems[0].density.map", "missing"},
      {"/systems/0/spacing", true, "systems[0].spacing", "expected a number"},
      {"/systems/0/follicles",
       {0.5, 0.5},
       "systems[0].follicles[0]",
       "expected [u, v], got a number"},
      {"/systems/0/follicles",
       {{0.5}},
       "systems[0].follicles[0]",
       "expected [u, v], got 1 entries"},
      {"/systems/0/follicles", {{0.5, "a"}}, "systems[0].follicles[0][1]", "expected a number"},
      {"/systems/0/follicles", 3, "systems[0].follicles", "expected an array"},
      {"/systems/0/max_follicles", 10.5, "systems[0].max_follicles", "expected an integer"},
      {"/systems/0/barb_width", 0.004, "systems[0].barb_width",
       "expected [root, tip], got a number"},
      {"/systems/0/barb_width",
       {0.004},
       "systems[0].barb_width",
       "expected [root, tip], got 1 entries"},
      {"/systems/0/rachis_width",
       {0.004, "x"},
       "systems[0].rachis_width[1]",
       "expected a number or a map object"},
      {"/systems/0/color", {1, 1}, "systems[0].color", "expected [r, g, b], got 2 entries"},
      {"/systems/0/color", "red", "systems[0].color",
       "expected [r, g, b] or a map object, got a string"},
      {"/systems/0/color", {{"scale", 2}}, "systems[0].color.map", "missing"},
      {"/systems/0/vane", json::array(), "systems[0].vane", "expected an object"},
      {"/systems/0/vane", {{"t", "0.5"}}, "systems[0].vane.t", "expected an array, got a string"},
      {"/systems/0/vane",
       {{"curl", {1, 2, "3", 4}}},
       "systems[0].vane.curl[2]",
       "expected a number"},
      {"/systems/0/vane",
       {{"side_scale", {1}}},
       "systems[0].vane.side_scale",
       "expected [left, right], got 1 entries"},
      {"/systems/0/ribbons", 1, "systems[0].ribbons", "expected true or false, got an integer"},
      {"/systems/0/lod", "1", "systems[0].lod", "expected a number"},
      {"/systems/0/pattern", 7, "systems[0].pattern", "expected a string"},
      {"/systems/0/pattern_variations", 2.5, "systems[0].pattern_variations",
       "expected an integer"},
  };
  for (const Case& c : cases) {
    json g = minimal();
    g[json::json_pointer(c.pointer)] = c.value;
    expect_error(g, c.key, c.what);
  }
}

TEST_F(GroomTest, OutOfRange) {
  struct Case {
    const char* pointer;
    json value;
    const char* key;
    const char* what;
  };
  const Case cases[] = {
      {"/rest_frame", 2000000000, "rest_frame",
       "must be in [-1000000000, 1000000000], got 2000000000"},
      {"/format", {0, 480}, "format[0]", "must be in [1, 65536], got 0"},
      {"/format", {640, 70000}, "format[1]", "must be in [1, 65536], got 70000"},
      {"/format", {640, 480, 0}, "format[2]", "must be > 0, got 0"},
      {"/pixel_samples", 0, "pixel_samples", "must be in [1, 256], got 0"},
      {"/shading_rate", 0, "shading_rate", "must be > 0, got 0"},
      {"/camera", {{"fov", 180}}, "camera.fov", "must be in (0, 180), got 180"},
      {"/camera", {{"fov", 0}}, "camera.fov", "must be in (0, 180)"},
      {"/lights", {{{"intensity", -1}}}, "lights[0].intensity", "must be >= 0, got -1"},
      {"/lights",
       {{{"color", {-1, 0, 0}}}},
       "lights[0].color[0]",
       "must be in [0, 1000000], got -1"},
      {"/skin", {{"color", {0, 0, 2e6}}}, "skin.color[2]", "must be in [0, 1000000]"},
      {"/group_size", 0, "group_size", "must be in [1, 100000], got 0"},
      {"/group_size", 100001, "group_size", "must be in [1, 100000]"},
      {"/feathers_per_procedural", 0, "feathers_per_procedural", "must be in [1, 1000]"},
      {"/feathers_per_procedural", 1001, "feathers_per_procedural", "must be in [1, 1000]"},
      {"/systems/0/seed", -1, "systems[0].seed", "must be >= 0, got -1"},
      {"/systems/0/seed", 18446744073709551616.0, "systems[0].seed", "must be in [0, 2^64)"},
      {"/systems/0/density", 1.5, "systems[0].density", "must be in [0, 1], got 1.5"},
      {"/systems/0/density", -0.1, "systems[0].density", "must be in [0, 1], got -0.1"},
      {"/systems/0/spacing", 0, "systems[0].spacing", "must be > 0, got 0"},
      {"/systems/0/max_follicles", 0, "systems[0].max_follicles", "must be in [1, 2147483647]"},
      {"/systems/0/pattern_variations", 0, "systems[0].pattern_variations",
       "must be in [1, 64], got 0"},
      {"/systems/0/pattern_variations", 65, "systems[0].pattern_variations", "must be in [1, 64]"},
      {"/systems/0/max_follicles", 3000000000LL, "systems[0].max_follicles",
       "must be in [1, 2147483647]"},
      {"/systems/0/length", 0, "systems[0].length", "must be in (0, 1e+15], got 0"},
      {"/systems/0/length", 1e39, "systems[0].length", "must be in (0, 1e+15]"},
      {"/systems/0/polar", 1e39, "systems[0].polar", "is too large"},
      {"/systems/0/inclination", 91, "systems[0].inclination", "must be in [-90, 90], got 91"},
      {"/systems/0/curvature", -361, "systems[0].curvature", "must be in [-360, 360], got -361"},
      {"/systems/0/stiffness", 2, "systems[0].stiffness", "must be in [0, 1], got 2"},
      {"/systems/0/barbs", -1, "systems[0].barbs", "must be in [0, 20000], got -1"},
      {"/systems/0/barbs", 20001, "systems[0].barbs", "must be in [0, 20000]"},
      {"/systems/0/barb_width",
       {-0.1, 0.1},
       "systems[0].barb_width[0]",
       "must be in [0, 1000], got -0.1"},
      {"/systems/0/rachis_width",
       {0.1, 1001},
       "systems[0].rachis_width[1]",
       "must be in [0, 1000]"},
      {"/systems/0/color",
       {0.5, -0.5, 0.5},
       "systems[0].color[1]",
       "must be in [0, 1000000], got -0.5"},
      {"/systems/0/lod", 0, "systems[0].lod", "must be > 0, got 0"},
      {"/systems/0/vane",
       {{"length", {0.1, -0.1, 0.1, 0.1}}},
       "systems[0].vane.length[1]",
       "must be >= 0, got -0.1"},
      {"/systems/0/vane",
       {{"side_scale", {-1, 1}}},
       "systems[0].vane.side_scale[0]",
       "must be >= 0, got -1"},
  };
  for (const Case& c : cases) {
    json g = minimal();
    g[json::json_pointer(c.pointer)] = c.value;
    expect_error(g, c.key, c.what);
  }
}

TEST_F(GroomTest, BadNames) {
  json g = minimal();
  g["name"] = "out/robin";
  expect_error(g, "name", "must be a file name, without '/'");
  g = minimal();
  g["name"] = "";
  expect_error(g, "name", "must not be empty");
  g = minimal();
  g["systems"] = {{{"name", "wing"}}, {{"name", "wing"}}};
  expect_error(g, "systems[1].name", "\"wing\" is also the name of systems[0]");
  g["systems"] = {{{"name", "system1"}}, json::object()};
  expect_error(g, "systems[1].name", "\"system1\" is also the name of systems[0]");
  g["systems"] = {{{"name", "a/b"}}};
  expect_error(g, "systems[0].name", "without '/'");
}

TEST_F(GroomTest, BadCamera) {
  json g = minimal();
  g["camera"] = {{"position", {1, 2, 3}}, {"look_at", {1, 2, 3}}};
  expect_error(g, "camera.look_at", "the same point as the position");
  g["camera"] = {{"position", {0, 0, -10}}, {"up", {0, 0, 2}}};
  expect_error(g, "camera.up", "parallel to the view direction");
  g["camera"] = {{"up", {0, 0, 0}}};
  expect_error(g, "camera.up", "zero or parallel");
}

TEST_F(GroomTest, DistantLightNeedsADirection) {
  json g = minimal();
  g["lights"] = {{{"from", {1, 1, 1}}, {"to", {1, 1, 1}}}};
  expect_error(g, "lights[0].to", "a distant light needs a direction");
  g["lights"] = {{{"type", "point"}, {"from", {1, 1, 1}}, {"to", {1, 1, 1}}}};
  EXPECT_EQ(read(g).lights[0].type, "point");
}

TEST_F(GroomTest, BadFrameRange) {
  json g = minimal();
  g["frames"] = "1-x";
  expect_error(g, "frames", "frame range '1-x'");
  g["frames"] = "10-1";
  expect_error(g, "frames", "frame range '10-1'");
  g["frames"] = "";
  expect_error(g, "frames", "must not be empty");
}

TEST_F(GroomTest, MissingHeaderFile) {
  json g = minimal();
  g["header"] = "header.rib";
  expect_error(g, "header", path("header.rib") + ": no such file");
}

TEST_F(GroomTest, MissingCache) {
  json g = minimal();
  g.erase("cache");
  expect_error(g, "cache", "missing");
  g["cache"] = json::object();
  expect_error(g, "cache", "needs obj_sequence, or rest and pc2");
  g["cache"] = "bird.obj";
  expect_error(g, "cache", "expected an object, got a string");
}

TEST_F(GroomTest, BothCacheForms) {
  json g = minimal();
  g["cache"] = {{"obj_sequence", "a.####.obj"}, {"rest", "a.obj"}, {"pc2", "a.pc2"}};
  expect_error(g, "cache", "give either obj_sequence, or rest and pc2, not both");
  g["cache"] = {{"obj_sequence", "a.####.obj"}, {"pc2", "a.pc2"}};
  expect_error(g, "cache", "not both");
}

TEST_F(GroomTest, Shutter) {
  json g = minimal();
  EXPECT_FALSE(read(g).motion_blur());
  g["shutter"] = {0.0, 0.5};
  g["motion_samples"] = 3;
  const Groom r = read(g);
  EXPECT_TRUE(r.motion_blur());
  EXPECT_EQ(r.shutter_open, 0.0f);
  EXPECT_EQ(r.shutter_close, 0.5f);
  EXPECT_EQ(r.motion_samples, 3);
  g["shutter"] = {0.5, 0.0};
  expect_error(g, "shutter", "closes before it opens");
  g["shutter"] = {0.0, 2.0};
  expect_error(g, "shutter[1]", "");
  g["shutter"] = {0.0, 0.5};
  g["motion_samples"] = 17;
  expect_error(g, "motion_samples", "");
}

TEST_F(GroomTest, IncompleteCache) {
  json g = minimal();
  g["cache"] = {{"rest", "a.obj"}};
  expect_error(g, "cache.pc2", "missing");
  g["cache"] = {{"pc2", "a.pc2"}};
  expect_error(g, "cache.rest", "missing");
  g["cache"] = {{"obj_sequence", "bird.obj"}};
  expect_error(g, "cache.obj_sequence", "has no frame number placeholder");
  g["cache"] = {{"obj_sequence", ""}};
  expect_error(g, "cache.obj_sequence", "must not be empty");
  g["cache"] = {{"rest", "a.obj"}, {"pc2", 3}};
  expect_error(g, "cache.pc2", "expected a string");
}

TEST_F(GroomTest, FolderThatLooksLikeAFramePattern) {
  fs::create_directories(dir_ / "take#2");
  const std::string file = path("take#2/bird.groom.json");
  write(file, minimal().dump());
  try {
    read_groom(file);
    FAIL() << "read";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(file + ": cache.obj_sequence: the groom's folder", 0), 0u)
        << e.what();
  }
  // An absolute pattern does not take the folder.
  json g = minimal();
  g["cache"]["obj_sequence"] = "/data/bird.####.obj";
  write(file, g.dump());
  EXPECT_EQ(read_groom(file).obj_sequence, "/data/bird.####.obj");
}

TEST_F(GroomTest, MissingSystems) {
  json g = minimal();
  g.erase("systems");
  expect_error(g, "systems", "missing");
  g["systems"] = json::array();
  expect_error(g, "systems", "empty");
}

TEST_F(GroomTest, BadVaneArrays) {
  struct Case {
    json vane;
    const char* key;
    const char* what;
  };
  const Case cases[] = {
      {{{"t", {0.5}}}, "systems[0].vane.t", "expected 2 to 8 entries, got 1"},
      {{{"t", {0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9}}},
       "systems[0].vane.t",
       "expected 2 to 8 entries, got 9"},
      {{{"t", {0.2, 0.5, 0.4, 1.0}}},
       "systems[0].vane.t[2]",
       "strictly increasing: 0.4 does not follow 0.5"},
      {{{"t", {0.2, 0.5, 0.5, 1.0}}}, "systems[0].vane.t[2]", "strictly increasing"},
      {{{"t", {-0.1, 0.5, 0.8, 1.0}}}, "systems[0].vane.t[0]", "must be in [0, 1], got -0.1"},
      {{{"t", {0.2, 0.5, 0.8, 1.5}}}, "systems[0].vane.t[3]", "must be in [0, 1], got 1.5"},
      {{{"t", {0.2, 0.5, 0.8, 0.9, 1.0}}, {"length", {1, 1, 1, 1}}},
       "systems[0].vane.length",
       "expected 5 entries, one per t, got 4"},
      {{{"t", {0.2, 1.0}}, {"length", {1, 1}}, {"angle", {1, 1}}, {"curl", {1, 1}}},
       "systems[0].vane.lift",
       "missing: t has 2 entries, so lift needs 2 too"},
      {{{"angle", {1, 2, 3}}}, "systems[0].vane.angle", "expected 4 entries, one per t, got 3"},
      {{{"t", {0.2, 0.4, 0.6, 0.8}}, {"curl", {1, 2, 3, 4, 5}}},
       "systems[0].vane.curl",
       "expected 4 entries"},
  };
  for (const Case& c : cases) {
    json g = minimal();
    g["systems"][0]["vane"] = c.vane;
    expect_error(g, c.key, c.what);
  }
}

TEST_F(GroomTest, BadMapObjects) {
  write_map("maps/a.exr", 0.5f);
  json g = minimal();
  g["systems"][0]["length"] = {{"map", "maps/a.exr"}, {"channel", "x"}};
  expect_error(g, "systems[0].length.channel", "expected \"r\", \"g\", \"b\" or \"a\", got \"x\"");
  g["systems"][0]["length"] = {{"map", "maps/a.exr"}, {"channel", "R"}};
  expect_error(g, "systems[0].length.channel", "got \"R\"");
  g["systems"][0]["length"] = {{"map", "maps/a.exr"}, {"scale", "2"}};
  expect_error(g, "systems[0].length.scale", "expected a number");
  g["systems"][0]["length"] = {{"map", ""}};
  expect_error(g, "systems[0].length.map", "must not be empty");
}

TEST_F(GroomTest, MissingMapFile) {
  json g = minimal();
  g["systems"][0]["inclination"] = {{"map", "maps/absent.exr"}};
  expect_error(g, "systems[0].inclination.map", path("maps/absent.exr") + ": no such file");
  g = minimal();
  g["systems"][0]["region"] = "maps/absent.exr";
  expect_error(g, "systems[0].region", path("maps/absent.exr") + ": no such file");
  g = minimal();
  g["systems"][0]["color"] = {{"map", "maps/absent.exr"}};
  expect_error(g, "systems[0].color.map", path("maps/absent.exr") + ": no such file");
  g = minimal();
  g["systems"][0]["barb_width"] = {0.1, {{"map", "maps/absent.exr"}}};
  expect_error(g, "systems[0].barb_width[1].map", path("maps/absent.exr") + ": no such file");
}

TEST_F(GroomTest, CorruptMapFile) {
  write(path("maps/text.exr"), "not an image\n");
  json g = minimal();
  g["systems"][0]["length"] = {{"map", "maps/text.exr"}};
  expect_error(g, "systems[0].length.map", path("maps/text.exr") + ": cannot read OpenEXR image");
  // A truncated map.
  write_map("maps/good.exr", 0.5f);
  std::ifstream in(path("maps/good.exr"), std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  write(path("maps/cut.exr"), bytes.substr(0, bytes.size() / 2));
  g = minimal();
  g["systems"][0]["region"] = "maps/cut.exr";
  expect_error(g, "systems[0].region", path("maps/cut.exr") + ": cannot read OpenEXR image");
}

TEST_F(GroomTest, ErrorsNameTheFileAsGiven) {
  // A relative groom path is named as given.
  const fs::path before = fs::current_path();
  fs::current_path(dir_);
  write("g.json", R"({"cache": {"obj_sequence": "a.#.obj"}, "systems": [{"barbz": 1}]})");
  std::string msg;
  try {
    read_groom("g.json");
  } catch (const InputError& e) {
    msg = e.what();
  }
  fs::current_path(before);
  EXPECT_EQ(msg, "g.json: systems[0].barbz: unknown key (did you mean \"barbs\"?)");
}

}  // namespace
}  // namespace feathers
