// ComediBackend without a board: configure fails clearly and leaves the backend Unconfigured.
#include <gtest/gtest.h>

#include <comedilib.h>

#include "config/load.hpp"
#include "hal/comedi_backend.hpp"
#include "hal/make_backend.hpp"

namespace shake::hal::comedi_backend_test {
namespace {

config::RigConfig comedi_rig() {
  return config::load_rig_config_or_throw(std::string(SHAKE_SOURCE_DIR) +
                                          "/config/comedi-example.yaml");
}

TEST(ComediBackend, ConfigureWithoutTheBoardNamesTheDeviceAndTheReason) {
  const config::RigConfig rig = comedi_rig();
  ASSERT_EQ(rig.backend.comedi.valve_outputs.at(0).device, "/dev/comedi0");
  // What comedilib itself says about that device on this machine.
  ASSERT_EQ(comedi_open("/dev/comedi0"), nullptr) << "a real board is attached; test needs none";
  const std::string reason = comedi_strerror(comedi_errno());

  ComediBackend b;
  const auto err = b.configure(rig);
  ASSERT_TRUE(err.has_value());
  EXPECT_NE(err->find("/dev/comedi0"), std::string::npos) << *err;
  EXPECT_NE(err->find(reason), std::string::npos) << *err;
  // The file, line and key of the device, before anything else is tried on it.
  const int line = rig.backend.comedi.devices.at(0).line;
  EXPECT_NE(err->find("comedi-example.yaml:" + std::to_string(line) +
                      ": backend.comedi.devices (/dev/comedi0): cannot open /dev/comedi0: "),
            std::string::npos)
      << *err;
  EXPECT_EQ(b.state(), State::Unconfigured);
  EXPECT_EQ(b.last_error(), *err);
  EXPECT_TRUE(b.actuator_names().empty());
  SensorFrame f;
  EXPECT_EQ(b.read(f), IoStatus::Error);
  EXPECT_EQ(b.write(CommandFrame{}), IoStatus::Error);
}

TEST(ComediBackend, ChannelMapOfTheWrongLengthIsNamed) {
  config::RigConfig rig = comedi_rig();
  rig.backend.comedi.pressure_inputs.pop_back();
  rig.backend.comedi.valve_outputs.pop_back();
  ComediBackend b;
  const auto err = b.configure(rig);
  ASSERT_TRUE(err.has_value());
  EXPECT_NE(err->find("backend.comedi.valve_outputs: 15 channels for 16 actuators"),
            std::string::npos)
      << *err;
  EXPECT_EQ(b.state(), State::Unconfigured);
}

TEST(MakeBackend, ComediKindGivesTheComediBackend) {
  const auto b = make_backend(comedi_rig());
  EXPECT_NE(dynamic_cast<ComediBackend*>(b.get()), nullptr);
  EXPECT_EQ(b->state(), State::Unconfigured);
}

}  // namespace
}  // namespace shake::hal::comedi_backend_test
