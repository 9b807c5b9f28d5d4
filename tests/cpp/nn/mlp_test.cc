#include "nn/mlp.h"

#include <cstdio>
#include <fstream>

#include <gtest/gtest.h>

#include "support/alloc_counter.h"
#include "support/file_bytes.h"
#include "support/random_matrix.h"

namespace copac::nn {
namespace {

// L = sum(y .* r) for a fixed random r, so dL/dy = r; compared against central differences
// of L in each parameter and each input. Where a ReLU kink lies within h of the point, the
// one-sided differences disagree and that coordinate is skipped (at most a few are).
void CheckGradients(Activation hidden, Activation output) {
  std::mt19937_64 rng(7);
  Mlp mlp(MlpSettings{{4, 6, 5, 3}, hidden, output});
  mlp.InitUniform(rng);
  const Matrix x = RandomMatrix(8, 4, rng);
  const Matrix r = RandomMatrix(8, 3, rng);
  auto loss = [&](const Matrix& input) { return static_cast<double>((mlp.Forward(input).array() * r.array()).sum()); };

  const double base = loss(x);
  const Matrix grad_x = mlp.Backward(r);
  const Vector grad_p = mlp.gradients();

  const float h = 2e-3f;
  int checked = 0, skipped = 0;
  auto compare = [&](double analytic, double up, double down, const char* kind, Eigen::Index i) {
    const double right = (up - base) / h, left = (base - down) / h;
    if (std::abs(right - left) > 0.05 + 0.1 * std::abs(right)) {
      ++skipped;
      return;
    }
    ++checked;
    const double numeric = (up - down) / (2 * h);
    EXPECT_NEAR(analytic, numeric, 2e-3 + 1e-2 * std::abs(numeric))
        << ActivationName(hidden) << "/" << ActivationName(output) << " " << kind << " " << i;
  };
  for (Eigen::Index i = 0; i < mlp.parameters().size(); ++i) {
    const float saved = mlp.parameters()[i];
    mlp.parameters()[i] = saved + h;
    const double up = loss(x);
    mlp.parameters()[i] = saved - h;
    const double down = loss(x);
    mlp.parameters()[i] = saved;
    compare(grad_p[i], up, down, "parameter", i);
  }
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    Matrix xp = x, xm = x;
    xp.data()[i] += h;
    xm.data()[i] -= h;
    compare(grad_x.data()[i], loss(xp), loss(xm), "input", i);
  }
  EXPECT_LE(skipped, (checked + skipped) / 20) << "too many coordinates near a kink";
}

TEST(Mlp, GradientsReluIdentity) { CheckGradients(Activation::kRelu, Activation::kIdentity); }
TEST(Mlp, GradientsTanhTanh) { CheckGradients(Activation::kTanh, Activation::kTanh); }
TEST(Mlp, GradientsSiluIdentity) { CheckGradients(Activation::kSilu, Activation::kIdentity); }
TEST(Mlp, GradientsIdentityRelu) { CheckGradients(Activation::kIdentity, Activation::kRelu); }

TEST(Mlp, InputGradientEqualsBackwardAndKeepsParameterGradients) {
  std::mt19937_64 rng(3);
  Mlp mlp(MlpSettings{{3, 8, 2}, Activation::kTanh, Activation::kIdentity});
  mlp.InitUniform(rng);
  const Matrix x = RandomMatrix(5, 3, rng), r = RandomMatrix(5, 2, rng);
  mlp.Forward(x);
  const Matrix full = mlp.Backward(r);
  const Vector grads = mlp.gradients();
  mlp.Forward(x);
  const Matrix input_only = mlp.InputGradient(2 * r);
  EXPECT_TRUE(input_only.isApprox(2 * full));
  EXPECT_TRUE(mlp.gradients() == grads);
}

TEST(Mlp, ForwardMatchesManualComputation) {
  Mlp mlp(MlpSettings{{2, 2, 1}, Activation::kRelu, Activation::kIdentity});
  Vector p(9);
  // W1 = [[1, -1], [2, 0.5]], b1 = [0, -3], W2 = [[1, 2]], b2 = [0.25]
  p << 1, -1, 2, 0.5, 0, -3, 1, 2, 0.25;
  mlp.SetParameters(p);
  Matrix x(2, 2);
  x << 1, 2, 3, -1;
  const Matrix& y = mlp.Forward(x);
  // row 0: z1 = [1 - 2, 2 + 1 - 3] = [-1, 0] -> h = [0, 0] -> y = 0.25
  // row 1: z1 = [3 + 1, 6 - 0.5 - 3] = [4, 2.5] -> y = 4 + 5 + 0.25 = 9.25
  EXPECT_FLOAT_EQ(y(0, 0), 0.25f);
  EXPECT_FLOAT_EQ(y(1, 0), 9.25f);
}

TEST(Mlp, NoAllocationAfterFirstCallAtABatchSize) {
  std::mt19937_64 rng(1);
  for (int width : {32, 64, 256}) {
    for (int batch : {1, 64, 256}) {
      Mlp mlp(MlpSettings{{12, width, width, 1}});
      mlp.InitUniform(rng);
      const Matrix x = RandomMatrix(batch, 12, rng), g = RandomMatrix(batch, 1, rng);
      mlp.Forward(x);
      mlp.Backward(g);
      testing::AllocationCounter counter;
      mlp.Forward(x);
      mlp.Backward(g);
      mlp.InputGradient(g);
      EXPECT_EQ(counter.count(), 0u) << "width " << width << " batch " << batch;
    }
  }
}

TEST(Mlp, RejectsBadShapesAndSettings) {
  EXPECT_THROW(Mlp(MlpSettings{{3}}), std::invalid_argument);
  EXPECT_THROW(Mlp(MlpSettings{{3, 0, 1}}), std::invalid_argument);
  Mlp mlp(MlpSettings{{3, 4, 1}});
  EXPECT_THROW(mlp.Forward(Matrix::Zero(2, 4)), std::invalid_argument);
  mlp.Forward(Matrix::Zero(2, 3));
  EXPECT_THROW(mlp.Backward(Matrix::Zero(3, 1)), std::invalid_argument);
  EXPECT_THROW(mlp.SetParameters(Vector::Zero(5)), std::invalid_argument);
}

class MlpFile : public ::testing::Test {
 protected:
  // one file per test: ctest runs tests in parallel processes
  std::string path_ =
      ::testing::TempDir() + "/" + ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".bin";
  void TearDown() override { std::remove(path_.c_str()); }
};

TEST_F(MlpFile, SaveLoadRoundTrip) {
  std::mt19937_64 rng(11);
  Mlp mlp(MlpSettings{{5, 7, 3}, Activation::kSilu, Activation::kTanh});
  mlp.InitUniform(rng);
  mlp.Save(path_);
  const Mlp loaded = Mlp::Load(path_);
  EXPECT_EQ(loaded.settings().sizes, mlp.settings().sizes);
  EXPECT_EQ(loaded.settings().hidden, Activation::kSilu);
  EXPECT_EQ(loaded.settings().output, Activation::kTanh);
  EXPECT_TRUE(loaded.parameters() == mlp.parameters());
}

TEST_F(MlpFile, TruncatedOrCorruptFilesAreRejected) {
  Mlp mlp(MlpSettings{{5, 7, 3}});
  mlp.Save(path_);
  const std::string bytes = test::ReadFileBytes(path_);
  auto write = [&](const std::string& b) { test::WriteFileBytes(path_, b); };
  write(bytes.substr(0, bytes.size() - 9));
  EXPECT_THROW(Mlp::Load(path_), std::runtime_error);
  std::string flipped = bytes;
  flipped[40] ^= 0x10;
  write(flipped);
  try {
    Mlp::Load(path_);
    FAIL() << "corrupt file loaded";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("checksum"), std::string::npos) << e.what();
  }
  EXPECT_THROW(Mlp::Load(path_ + ".missing"), std::runtime_error);
}

}  // namespace
}  // namespace copac::nn
