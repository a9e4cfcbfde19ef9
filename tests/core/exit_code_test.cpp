// The command's exit codes, from the exception that ended it (README, "Exit codes").
#include "core/error.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <new>

using namespace terminus;
using ::testing::HasSubstr;

namespace {

int code_of(std::exception_ptr e, std::string& message) { return describe_exception(e, message); }

TEST(ExitCode, ABrokenInvariantIsAnInternalErrorWithCode3) {
  std::string message;
  EXPECT_EQ(code_of(std::make_exception_ptr(std::logic_error("schedule out of order")), message), 3);
  EXPECT_THAT(message, HasSubstr("internal error: schedule out of order"));
  EXPECT_THAT(message, HasSubstr("bug in terminus"));
  EXPECT_EQ(code_of(std::make_exception_ptr(std::out_of_range("map::at")), message), 3);
}

TEST(ExitCode, BadInputIs2AndAFailedRunIs1) {
  std::string message;
  EXPECT_EQ(code_of(std::make_exception_ptr(UsageError("--out x.txt: unknown format")), message), 2);
  EXPECT_EQ(message, "error: --out x.txt: unknown format\n");
  EXPECT_EQ(code_of(std::make_exception_ptr(std::invalid_argument("rtol must be positive")), message), 2);
  EXPECT_EQ(code_of(std::make_exception_ptr(DiagramError(SourceLocation{}, "unknown name 'y'")), message), 2);
  EXPECT_THAT(message, HasSubstr("unknown name 'y'"));
  EXPECT_EQ(code_of(std::make_exception_ptr(SimulationError(1.5, "solve 'dx': matrix is singular")), message), 1);
  EXPECT_EQ(message, "error: at t = 1.5: solve 'dx': matrix is singular\n");
  EXPECT_EQ(code_of(std::make_exception_ptr(42), message), 3);
}

}  // namespace
