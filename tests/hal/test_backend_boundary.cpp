// The Backend base class: exceptions stop at the HAL boundary and latch Error, which the
// backend reports and does not act on (the outputs are the station's decision).
// A minimal backend whose I/O throws on demand stands in for a failing driver.
#include <gtest/gtest.h>

#include <stdexcept>

#include "hal/backend.hpp"

namespace shake::hal::backend_boundary_test {
namespace {

class FlakyBackend final : public Backend {
 public:
  bool throw_on_read = false;
  std::array<double, kMaxActuators> last_written{};
  int writes = 0;

 protected:
  std::optional<std::string> do_configure(const config::RigConfig&,
                                          std::vector<std::string>& names) override {
    names = {"A", "B"};
    return std::nullopt;
  }
  void do_release() override {}
  void do_hold_null() noexcept override { last_written.fill(0.0); }
  IoStatus do_read(SensorFrame& frame) override {
    if (throw_on_read) throw std::runtime_error("ADC board vanished");
    frame.displacement_m[0] = 1.0;
    return IoStatus::Ok;
  }
  IoStatus do_write(const std::array<double, kMaxActuators>& valve, int) override {
    last_written = valve;
    ++writes;
    return IoStatus::Ok;
  }
};

TEST(BackendBoundary, ExceptionInTheRtPathLatchesErrorAndLeavesTheOutputsToTheCaller) {
  FlakyBackend b;
  ASSERT_FALSE(b.configure(config::RigConfig{}).has_value());
  ASSERT_FALSE(b.activate().has_value());
  CommandFrame c;
  c.actuators = 2;
  c.valve[0] = 0.7;
  ASSERT_EQ(b.write(c), IoStatus::Ok);
  EXPECT_EQ(b.last_written[0], 0.7);

  b.throw_on_read = true;
  SensorFrame f;
  EXPECT_EQ(b.read(f), IoStatus::Error);  // no exception escapes
  EXPECT_EQ(b.state(), State::Error);
  EXPECT_EQ(b.last_error(), "ADC board vanished");
  EXPECT_EQ(b.last_written[0], 0.7);       // the backend decides nothing itself
  EXPECT_EQ(b.write(c), IoStatus::Error);  // Error is reported on every call...
  EXPECT_EQ(b.last_written[0], 0.7);       // ...and what the caller sends still goes out
  CommandFrame null;                       // the station's answer to the error
  null.actuators = 2;
  EXPECT_EQ(b.write(null), IoStatus::Error);
  EXPECT_EQ(b.last_written[0], 0.0);
  EXPECT_TRUE(b.activate().has_value());  // no way back but configure

  b.throw_on_read = false;
  ASSERT_FALSE(b.configure(config::RigConfig{}).has_value());
  EXPECT_EQ(b.state(), State::Inactive);
  EXPECT_TRUE(b.last_error().empty());
  EXPECT_EQ(b.read(f), IoStatus::Ok);
}

TEST(BackendBoundary, InactiveWritesNullWhateverTheFrameSays) {
  FlakyBackend b;
  ASSERT_FALSE(b.configure(config::RigConfig{}).has_value());
  CommandFrame c;
  c.actuators = 2;
  c.valve[1] = -0.4;
  EXPECT_EQ(b.write(c), IoStatus::Ok);
  EXPECT_EQ(b.last_written[1], 0.0);
  EXPECT_EQ(b.writes, 1);
}

TEST(BackendBoundary, StateNamesAreReadable) {
  EXPECT_STREQ(state_name(State::Unconfigured), "unconfigured");
  EXPECT_STREQ(state_name(State::Active), "active");
}

}  // namespace
}  // namespace shake::hal::backend_boundary_test
