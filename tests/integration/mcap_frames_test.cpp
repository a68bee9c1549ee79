// The legs' frames of `locoman export --mcap` (/tf, replay/mcap_scene.hpp) put each knee and foot where
// the robot model's kinematics does: the chain base -> LEG_hip -> LEG_thigh -> LEG_calf -> LEG_foot of
// the exported transforms, composed here, against RobotModel::legChainInBody at the joint angles of the
// input exported at the same cycle; and the trunk's transform is the truth record's pose.

#include <gtest/gtest.h>

#include <map>
#include <regex>
#include <string>
#include <vector>

#include "locoman/config/robot_config.hpp"
#include "locoman/core/rotation.hpp"
#include "locoman/model/robot_model.hpp"
#include "support/program_runner.hpp"

namespace locoman {
namespace {

namespace fs = std::filesystem;
using test::readFile;
using test::runLocoman;

struct Transform {
  std::string parent;
  Vec3 t = Vec3::Zero();
  Quat q = Quat::Identity();
};

/// The last message starting with `start` in the file's bytes, up to the end of its JSON object.
std::string lastMessage(const std::string& b, const std::string& start) {
  const std::size_t at = b.rfind(start);
  if (at == std::string::npos) return {};
  int depth = 0;
  for (std::size_t i = at; i < b.size(); ++i) {
    if (b[i] == '{') ++depth;
    if (b[i] == '}' && --depth == 0) return b.substr(at, i + 1 - at);
  }
  return {};
}

std::vector<double> numbersOf(const std::string& json, const std::string& key) {
  std::vector<double> v;
  const std::size_t at = json.find("\"" + key + "\":[");
  if (at == std::string::npos) return v;
  std::size_t p = json.find('[', at) + 1;
  while (json[p] != ']') {
    std::size_t used = 0;
    v.push_back(std::stod(json.substr(p), &used));
    p += used;
    if (json[p] == ',') ++p;
  }
  return v;
}

TEST(McapFrames, TheLegChainsComposeToTheModelsKneesAndFeet) {
  const fs::path d = test::freshTempDir("locoman_mcap_frames", "stand");
  runLocoman("stand --seconds 0.7 --out " + (d / "out").string());  // exit 1: too short to finish standing
  ASSERT_TRUE(fs::exists(d / "out" / "run.lmlog"));
  const std::string file = (d / "run.mcap").string();
  ASSERT_EQ(runLocoman("export " + (d / "out" / "run.lmlog").string() + " --mcap " + file + " --every 100").exit_code, 0);
  const std::string b = readFile(file);
  // The last cycle exported (600): its /tf, input and truth messages.
  const std::string tf = lastMessage(b, R"({"transforms":[)");
  const std::string in = lastMessage(b, R"({"tick":600,"q_rad":[)");
  ASSERT_FALSE(tf.empty());
  ASSERT_FALSE(in.empty());
  std::map<std::string, Transform> frames;
  const std::regex one(
      R"re("parent_frame_id":"([^"]+)","child_frame_id":"([^"]+)","translation":\{"x":([^,]+),"y":([^,]+),"z":([^}]+)\},"rotation":\{"x":([^,]+),"y":([^,]+),"z":([^,]+),"w":([^}]+)\})re");
  for (auto it = std::sregex_iterator(tf.begin(), tf.end(), one); it != std::sregex_iterator(); ++it) {
    const std::smatch& m = *it;
    Transform x;
    x.parent = m[1];
    x.t = Vec3(std::stod(m[3]), std::stod(m[4]), std::stod(m[5]));
    x.q = Quat(std::stod(m[9]), std::stod(m[6]), std::stod(m[7]), std::stod(m[8]));
    EXPECT_NEAR(x.q.norm(), 1.0, 1e-12) << m[2];
    frames[m[2]] = x;
  }
  ASSERT_EQ(frames.size(), 17u) << tf.substr(0, 300);
  EXPECT_EQ(frames.at("base").parent, "world");
  const auto inBase = [&](std::string frame, Vec3 p) {
    while (frame != "base") {
      const Transform& x = frames.at(frame);
      p = x.q * p + x.t;
      frame = x.parent;
    }
    return p;
  };
  const std::vector<double> q = numbersOf(in, "q_rad");
  ASSERT_EQ(q.size(), 12u) << in.substr(0, 300);
  const RobotModel model(loadRobotConfig("config/robot/aliengo.yaml"));
  const char* const legs[] = {"FR", "FL", "RR", "RL"};
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const Vec3 ql(q[3 * leg], q[3 * leg + 1], q[3 * leg + 2]);
    const auto chain = model.legChainInBody(leg, ql);
    const std::string name = legs[leg];
    EXPECT_LT((inBase(name + "_hip", Vec3::Zero()) - chain[0]).norm(), 1e-12) << name;
    EXPECT_LT((inBase(name + "_thigh", Vec3::Zero()) - chain[1]).norm(), 1e-12) << name;
    EXPECT_LT((inBase(name + "_calf", Vec3::Zero()) - chain[2]).norm(), 1e-12) << name << " knee";
    EXPECT_LT((inBase(name + "_foot", Vec3::Zero()) - model.footPositionInBody(leg, ql)).norm(), 1e-12) << name << " foot";
    // The calf frame's -z points along the calf, knee to foot.
    const Vec3 along = frames.at(name + "_foot").t;
    EXPECT_NEAR(along.x(), 0.0, 1e-12);
    EXPECT_NEAR(along.y(), 0.0, 1e-12);
    EXPECT_LT(along.z(), 0.0);
  }
  // The trunk's transform is the truth record's pose at that cycle.
  const std::string truth = lastMessage(b, R"({"valid":true,"base":)");
  ASSERT_FALSE(truth.empty());
  const std::vector<double> p = numbersOf(truth, "position_m"), rpy = numbersOf(truth, "rpy_rad");
  ASSERT_EQ(p.size(), 3u);
  ASSERT_EQ(rpy.size(), 3u);
  EXPECT_LT((frames.at("base").t - Vec3(p[0], p[1], p[2])).norm(), 1e-12);
  EXPECT_LT(frames.at("base").q.angularDistance(quaternionFromEuler(Vec3(rpy[0], rpy[1], rpy[2]))), 1e-9);
}

}  // namespace
}  // namespace locoman
