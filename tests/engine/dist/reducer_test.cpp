#include "engine/dist/reducer.hpp"

#include <gtest/gtest.h>

#include "engine/diag/diagnostic.hpp"

namespace mountscreen::dist {
namespace {

TEST(PartRange, PartsCoverTheRowsInOrderWithSizesWithinOne) {
  for (const std::uint64_t n : {1u, 7u, 10u, 1000u}) {
    for (std::uint64_t parts = 1; parts <= std::min<std::uint64_t>(n, 9); ++parts) {
      std::uint64_t at = 0, smallest = n, largest = 0;
      for (std::uint64_t k = 0; k < parts; ++k) {
        const Range r = part_range(n, parts, k);
        EXPECT_EQ(r.begin, at);
        smallest = std::min(smallest, r.end - r.begin);
        largest = std::max(largest, r.end - r.begin);
        at = r.end;
      }
      EXPECT_EQ(at, n);
      EXPECT_LE(largest - smallest, 1u);
      EXPECT_GE(smallest, 1u);
    }
  }
}

Diagnostic diagnostic() {
  Diagnostic d;
  d.code = "some-code";
  d.span = {"file.req", 3, 14, 2, std::uint64_t{99}};
  d.message = "message";
  d.hint = "hint";
  d.candidates = {"a", "b"};
  return d;
}

TEST(SerializedError, InputErrorComesBackWithItsDiagnosticsAndText) {
  const std::string bytes =
      serialize_error(std::make_exception_ptr(InputError(diagnostic(), "source text")));
  try {
    rethrow_serialized(bytes);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    ASSERT_EQ(e.diagnostics().size(), 1u);
    const Diagnostic& d = e.diagnostics().items().front();
    EXPECT_EQ(d.code, "some-code");
    EXPECT_EQ(d.span.file, "file.req");
    EXPECT_EQ(d.span.line, 3u);
    EXPECT_EQ(d.span.column, 14u);
    EXPECT_EQ(d.span.length, 2u);
    EXPECT_EQ(d.span.byte_offset, std::optional<std::uint64_t>(99));
    EXPECT_EQ(d.message, "message");
    EXPECT_EQ(d.hint, "hint");
    EXPECT_EQ(d.candidates, (std::vector<std::string>{"a", "b"}));
    EXPECT_EQ(e.source_text(), "source text");
    EXPECT_EQ(render_text(e.diagnostics(), e.source_text()),
              render_text(diagnostic(), "source text"));
  }
}

TEST(SerializedError, RunErrorAndOtherErrorsKeepTheirKind) {
  EXPECT_THROW(rethrow_serialized(serialize_error(std::make_exception_ptr(RunError(diagnostic())))),
               RunError);
  try {
    rethrow_serialized(serialize_error(std::make_exception_ptr(std::out_of_range("what it says"))));
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "what it says");
  }
}

TEST(LocalReducer, SettleWithoutAnErrorReturnsAndWithOneRethrowsIt) {
  LocalReducer r;
  r.settle(nullptr);
  EXPECT_FALSE(r.error_settled());
  EXPECT_THROW(r.settled([] { throw InputError(diagnostic()); }), InputError);
  EXPECT_TRUE(r.error_settled());
}

TEST(LocalReducer, CollectivesAreTheIdentity) {
  LocalReducer r;
  std::vector<std::uint64_t> v{1, 2};
  r.sum(v);
  EXPECT_EQ(v, (std::vector<std::uint64_t>{1, 2}));
  EXPECT_EQ(r.gather("abc"), std::vector<std::string>{"abc"});
  EXPECT_EQ(r.all_gather("abc"), std::vector<std::string>{"abc"});
  EXPECT_EQ(r.rank(), 0);
  EXPECT_EQ(r.size(), 1);
  EXPECT_FALSE(r.peer_failed());
}

}  // namespace
}  // namespace mountscreen::dist
