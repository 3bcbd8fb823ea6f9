// naowalk's own test support: a handful of checking macros and a runner, no framework.
//
//   #include "check.hpp"
//   TEST_CASE(mpc_gain_sum) { CHECK_NEAR(kx(0), g.sum(), 1e-9); }
//   int main() { return naowalk::test::runAll(); }
//
// A failing check prints file:line, the expression, and the values involved, then the test case goes
// on (so one run reports every failure); the process exits non-zero if any check failed.
// `runAll()` takes an optional substring filter from argv[1]: `./test_mpc gain` runs matching cases.
#pragma once

#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <functional>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

namespace naowalk::test {

struct Case {
  const char* name;
  void (*fn)();
};

inline std::vector<Case>& registry() {
  static std::vector<Case> cases;
  return cases;
}

inline int& failures() {
  static int n = 0;
  return n;
}

inline const char*& currentCase() {
  static const char* name = "";
  return name;
}

struct Registrar {
  Registrar(const char* name, void (*fn)()) { registry().push_back({name, fn}); }
};

template <class T>
std::string show(const T& v) {
  std::ostringstream os;
  os.precision(17);
  if constexpr (std::is_enum_v<T>)
    os << static_cast<long long>(v) << " (enum)";
  else
    os << v;
  return os.str();
}
inline std::string show(bool v) { return v ? "true" : "false"; }
inline std::string show(const char* v) { return v ? std::string("\"") + v + "\"" : "null"; }
inline std::string show(const std::string& v) { return "\"" + v + "\""; }

inline void fail(const char* file, int line, const std::string& what) {
  ++failures();
  std::fprintf(stderr, "%s:%d: FAILED in %s: %s\n", file, line, currentCase(), what.c_str());
}

/// Run every registered case (or those whose name contains argv[1]); prints a summary line.
inline int runAll(int argc = 0, char** argv = nullptr) {
  const char* filter = argc > 1 ? argv[1] : nullptr;
  int run = 0, failed_cases = 0;
  for (const Case& c : registry()) {
    if (filter && !std::strstr(c.name, filter)) continue;
    currentCase() = c.name;
    const int before = failures();
    try {
      c.fn();
    } catch (const std::exception& e) {
      fail(__FILE__, __LINE__, std::string("unexpected exception: ") + e.what());
    } catch (...) {
      fail(__FILE__, __LINE__, "unexpected non-standard exception");
    }
    ++run;
    const bool ok = failures() == before;
    failed_cases += ok ? 0 : 1;
    std::printf("[%s] %s\n", ok ? " ok " : "FAIL", c.name);
  }
  std::printf("%d passed, %d failed\n", run - failed_cases, failed_cases);
  return failed_cases == 0 && run > 0 ? 0 : 1;
}

}  // namespace naowalk::test

#define NAOWALK_TEST_CAT2(a, b) a##b
#define NAOWALK_TEST_CAT(a, b) NAOWALK_TEST_CAT2(a, b)

/// Define a test case: TEST_CASE(name) { ...checks... }
#define TEST_CASE(name)                                                           \
  static void name();                                                             \
  static ::naowalk::test::Registrar NAOWALK_TEST_CAT(registrar_, name)(#name, name); \
  static void name()

#define CHECK(expr)                                                       \
  do {                                                                    \
    if (!(expr)) ::naowalk::test::fail(__FILE__, __LINE__, "CHECK(" #expr ")"); \
  } while (0)

#define NAOWALK_CHECK_OP(a, op, b)                                                          \
  do {                                                                                      \
    const auto naowalk_a_ = (a); /* copies: (a) may reference a temporary */                 \
    const auto naowalk_b_ = (b);                                                            \
    if (!(naowalk_a_ op naowalk_b_))                                                        \
      ::naowalk::test::fail(__FILE__, __LINE__,                                             \
                            "CHECK(" #a " " #op " " #b ") with " #a " = " +                 \
                                ::naowalk::test::show(naowalk_a_) + ", " #b " = " +          \
                                ::naowalk::test::show(naowalk_b_));                          \
  } while (0)

#define CHECK_EQ(a, b) NAOWALK_CHECK_OP(a, ==, b)
#define CHECK_NE(a, b) NAOWALK_CHECK_OP(a, !=, b)
#define CHECK_LT(a, b) NAOWALK_CHECK_OP(a, <, b)
#define CHECK_LE(a, b) NAOWALK_CHECK_OP(a, <=, b)
#define CHECK_GT(a, b) NAOWALK_CHECK_OP(a, >, b)
#define CHECK_GE(a, b) NAOWALK_CHECK_OP(a, >=, b)

/// |a − b| ≤ tol (fails on NaN).
#define CHECK_NEAR(a, b, tol)                                                               \
  do {                                                                                      \
    const double naowalk_a_ = (a), naowalk_b_ = (b), naowalk_t_ = (tol);                    \
    if (!(std::fabs(naowalk_a_ - naowalk_b_) <= naowalk_t_))                                \
      ::naowalk::test::fail(__FILE__, __LINE__,                                             \
                            "CHECK_NEAR(" #a ", " #b ", " #tol ") with " #a " = " +         \
                                ::naowalk::test::show(naowalk_a_) + ", " #b " = " +          \
                                ::naowalk::test::show(naowalk_b_) + ", |diff| = " +          \
                                ::naowalk::test::show(std::fabs(naowalk_a_ - naowalk_b_)));  \
  } while (0)

/// The statement throws an exception of type `ExType` whose what() contains `substring`.
#define CHECK_THROWS_WITH(stmt, ExType, substring)                                          \
  do {                                                                                      \
    bool naowalk_thrown_ = false;                                                           \
    try {                                                                                   \
      stmt;                                                                                 \
    } catch (const ExType& naowalk_e_) {                                                    \
      naowalk_thrown_ = true;                                                               \
      if (!std::strstr(naowalk_e_.what(), substring))                                       \
        ::naowalk::test::fail(__FILE__, __LINE__,                                           \
                              std::string("exception message \"") + naowalk_e_.what() +     \
                                  "\" lacks \"" + (substring) + "\"");                      \
    }                                                                                       \
    if (!naowalk_thrown_)                                                                   \
      ::naowalk::test::fail(__FILE__, __LINE__, "expected " #ExType " from: " #stmt);       \
  } while (0)

#define CHECK_NOTHROW(stmt)                                                                 \
  do {                                                                                      \
    try {                                                                                   \
      stmt;                                                                                 \
    } catch (const std::exception& naowalk_e_) {                                            \
      ::naowalk::test::fail(__FILE__, __LINE__,                                             \
                            std::string("unexpected exception from " #stmt ": ") +          \
                                naowalk_e_.what());                                         \
    }                                                                                       \
  } while (0)

/// Define main() for a test binary.
#define NAOWALK_TEST_MAIN() \
  int main(int argc, char** argv) { return ::naowalk::test::runAll(argc, argv); }
