#include "render/mujoco_renderer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "sim/mujoco_guard.h"
#include "support/alloc_counter.h"

namespace copac::render {
namespace {

// An arm on a hinge over a floor: turning the hinge moves a large part of the frame.
constexpr char kArm[] = R"(
<mujoco>
  <worldbody>
    <light pos="0 0 3" dir="0 0 -1"/>
    <geom type="plane" size="2 2 0.1" rgba="0.3 0.3 0.3 1"/>
    <body pos="0 0 0.2">
      <joint name="hinge" type="hinge" axis="0 0 1"/>
      <geom type="box" size="0.6 0.08 0.08" pos="0.6 0 0" rgba="0.9 0.2 0.2 1"/>
    </body>
  </worldbody>
</mujoco>)";

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};

class MujocoRendererTest : public ::testing::Test {
 protected:
  void SetUp() override {
    sim::InstallMujocoHandlers();
    const std::string path = ::testing::TempDir() + "render_arm.xml";
    std::ofstream(path) << kArm;
    char error[256] = "";
    model_.reset(mj_loadXML(path.c_str(), nullptr, error, sizeof error));
    ASSERT_NE(model_, nullptr) << error;
    data_.reset(mj_makeData(model_.get()));
    mj_forward(model_.get(), data_.get());
  }

  std::unique_ptr<mjModel, ModelDeleter> model_;
  std::unique_ptr<mjData, DataDeleter> data_;
};

double ChangedFraction(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b) {
  size_t changed = 0;
  for (size_t i = 0; i < a.size(); i += 3) {
    for (int c = 0; c < 3; ++c) {
      if (std::abs(int(a[i + c]) - int(b[i + c])) > 8) {
        ++changed;
        break;
      }
    }
  }
  return double(changed) / double(a.size() / 3);
}

TEST_F(MujocoRendererTest, FramesShowTheState) {
  RenderSettings settings;
  settings.width = 96;
  settings.height = 64;
  settings.camera.distance = 3.0;
  settings.camera.elevation = -60.0;
  MujocoRenderer renderer(model_.get(), settings);
  std::vector<uint8_t> first(96 * 64 * 3), again(first.size()), turned(first.size());
  renderer.Render(data_.get(), first.data());
  uint8_t low = 255, high = 0;
  for (uint8_t v : first) low = std::min(low, v), high = std::max(high, v);
  EXPECT_GT(high - low, 50) << "a frame of one colour shows no scene";

  renderer.Render(data_.get(), again.data());
  EXPECT_EQ(first, again);

  data_->qpos[0] = 1.5;
  mj_forward(model_.get(), data_.get());
  renderer.Render(data_.get(), turned.data());
  EXPECT_GT(ChangedFraction(first, turned), 0.01);
}

// The CPU side of a frame (MuJoCo's scene update, the renderer's own code) allocates nothing;
// the GL driver may (Mesa's llvmpipe mallocs in mjr_render), which is why frames stay off the
// per-step path.
TEST_F(MujocoRendererTest, TheSceneUpdateAllocatesNothing) {
  mjvScene scene;
  mjvCamera camera;
  mjvOption option;
  mjvPerturb perturb;
  mjv_defaultScene(&scene);
  mjv_defaultCamera(&camera);
  mjv_defaultOption(&option);
  mjv_defaultPerturb(&perturb);
  mjv_makeScene(model_.get(), &scene, 1000);
  mjv_updateScene(model_.get(), data_.get(), &option, &perturb, &camera, mjCAT_ALL, &scene);
  {
    testing::AllocationCounter counter;
    mjv_updateScene(model_.get(), data_.get(), &option, &perturb, &camera, mjCAT_ALL, &scene);
    EXPECT_EQ(counter.count(), 0u);
  }
  EXPECT_GT(scene.ngeom, 1);
  mjv_freeScene(&scene);
}

TEST_F(MujocoRendererTest, BadSettingsNameTheField) {
  RenderSettings settings;
  settings.height = 5000;
  EXPECT_THROW(
      {
        try {
          MujocoRenderer(model_.get(), settings);
        } catch (const std::invalid_argument& e) {
          EXPECT_STREQ(e.what(), "RenderSettings.height should be in [1, 4096], got 5000");
          throw;
        }
      },
      std::invalid_argument);
  settings.height = 64;
  settings.camera.camera_id = 0;  // the model has no camera
  EXPECT_THROW(MujocoRenderer(model_.get(), settings), std::invalid_argument);
  settings.camera.camera_id = -1;
  settings.camera.azimuth = std::nan("");
  EXPECT_THROW(MujocoRenderer(model_.get(), settings), std::invalid_argument);
}

}  // namespace
}  // namespace copac::render
