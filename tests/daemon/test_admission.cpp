// Who gets a connection when the socket's are taken (daemon/lib/admission.hpp).
#include <gtest/gtest.h>

#include "daemon/lib/admission.hpp"

namespace shake::daemon::admission_test {
namespace {

using Kind = Admission::Kind;
constexpr AdmissionLimits kLimits{8, 5};

TEST(Admission, RoomLeftAdmitsAnyoneUnderTheirOwnCap) {
  EXPECT_EQ(admit({}, 1000, kLimits).kind, Kind::Admit);
  EXPECT_EQ(admit({{1000, 4}, {0, 3}}, 1000, kLimits).kind, Kind::Admit);
}

TEST(Admission, OneUserPastTheirCapIsRefusedEvenWithRoomLeft) {
  const Admission a = admit({{1000, 5}}, 1000, kLimits);
  EXPECT_EQ(a.kind, Kind::Refuse);
  EXPECT_NE(a.reason.find("this user holds 5 connections, the most one user may (5)"),
            std::string::npos)
      << a.reason;
}

TEST(Admission, WhenFullANewcomerTakesThePlaceOfTheLargestHolder) {
  // 5 of a viewer's and 3 of another's: an operator with none gets in at the viewer's cost.
  const Admission a = admit({{1000, 5}, {1001, 3}}, 0, kLimits);
  EXPECT_EQ(a.kind, Kind::EvictThenAdmit);
  EXPECT_EQ(a.evict_from, 1000u);
  // The second holder, with 3, still gets one of the viewer's 5.
  EXPECT_EQ(admit({{1000, 5}, {1001, 3}}, 1001, kLimits).kind, Kind::EvictThenAdmit);
}

TEST(Admission, WhenFullAndNoOneHoldsTwoMoreTheNewcomerIsRefused) {
  // 4 and 4: the second would only trade places with the first (and back): refused.
  const Admission a = admit({{1000, 4}, {1001, 4}}, 1001, kLimits);
  EXPECT_EQ(a.kind, Kind::Refuse);
  EXPECT_NE(a.reason.find("at most 8 connections at once"), std::string::npos) << a.reason;
  // 4 and 3 with a newcomer holding 3: 4 is not two more than 3.
  EXPECT_EQ(admit({{1000, 4}, {1001, 3}, {0, 1}}, 1001, kLimits).kind, Kind::Refuse);
  // ... but a newcomer holding none takes one of the 4.
  EXPECT_EQ(admit({{1000, 4}, {1001, 4}}, 0, kLimits).kind, Kind::EvictThenAdmit);
}

}  // namespace
}  // namespace shake::daemon::admission_test
