// The error vocabulary across the wire: every kind a server sends comes back as itself,
// and what a client cannot place is internal, never a kind it would retry.
#include "proto/wire_error.h"

#include <gtest/gtest.h>

#include <set>

#include "proto/error.h"

namespace flocke {
namespace {

constexpr ErrorKind kLastKind = ErrorKind::kInternal;

TEST(WireError, EveryKindTheServerSendsComesBackAsItselfWithANameOfItsOwn) {
  std::set<std::string_view> names;
  for (int k = 0; k <= static_cast<int>(kLastKind); ++k) {
    const auto kind = static_cast<ErrorKind>(k);
    names.insert(error_kind_name(kind));
    if (kind == ErrorKind::kLinkLost) continue;  // a client's own, never sent
    EXPECT_EQ(error_kind_of(wire_error_code(kind)), kind) << error_kind_name(kind);
  }
  EXPECT_EQ(names.size(), static_cast<std::size_t>(kLastKind) + 1);
  EXPECT_EQ(names.count("?"), 0u);
}

TEST(WireError, ACodeTheClientCannotPlaceIsInternalNotAKindItWouldRetry) {
  EXPECT_EQ(error_kind_of(static_cast<proto::ErrorCode>(99)), ErrorKind::kInternal);
  EXPECT_EQ(error_kind_of(proto::ERROR_UNSPECIFIED), ErrorKind::kInternal);
  EXPECT_FALSE(may_succeed_later(error_kind_of(static_cast<proto::ErrorCode>(99))));
}

}  // namespace
}  // namespace flocke
