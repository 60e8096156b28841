// Invariant checks for module boundaries. A failed check is a bug in the caller or in this
// project, never bad user input (that gets a located error message instead): it throws
// tof::CheckError with the expression, both operands and the source location, so a test or the
// CLI reports it instead of aborting. The operands of TOF_CHECK_OP are evaluated again for the
// message when the check fails: pass values, not calls with side effects.
//   TOF_CHECK(cond) << optional context;   TOF_CHECK_EQ(a, b), _NE, _LT, _LE, _GT, _GE
//   TOF_DCHECK*: the same, compiled out under NDEBUG (hot loops).
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace tof {

class CheckError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

namespace detail {

// Collects the message; throws from its destructor's caller via raise() (see TOF_CHECK_OP).
class CheckMessage {
 public:
  CheckMessage(const char* file, int line, const std::string& what) {
    os_ << file << ":" << line << ": check failed: " << what;
  }
  template <class T>
  CheckMessage& operator<<(const T& v) {
    if (!context_) {
      os_ << " (";
      context_ = true;
    }
    os_ << v;
    return *this;
  }
  [[noreturn]] void raise() {
    if (context_) os_ << ")";
    throw CheckError(os_.str());
  }

 private:
  std::ostringstream os_;
  bool context_ = false;
};

// Makes `TOF_CHECK(x) << "..."` a single expression that throws after the stream is built.
struct CheckVoidify {
  [[noreturn]] void operator&(CheckMessage& m) { m.raise(); }
  [[noreturn]] void operator&(CheckMessage&& m) { m.raise(); }
};

template <class A, class B>
std::string check_operands(const char* expr, const A& a, const B& b) {
  std::ostringstream os;
  os << expr << " (" << a << " vs " << b << ")";
  return os.str();
}

}  // namespace detail
}  // namespace tof

#define TOF_CHECK(cond) \
  (cond) ? (void)0 : ::tof::detail::CheckVoidify() & ::tof::detail::CheckMessage(__FILE__, __LINE__, #cond)

#define TOF_CHECK_OP(a, op, b)                                     \
  ((a)op(b)) ? (void)0                                             \
             : ::tof::detail::CheckVoidify() &                     \
                   ::tof::detail::CheckMessage(__FILE__, __LINE__, \
                                               ::tof::detail::check_operands(#a " " #op " " #b, (a), (b)))

#define TOF_CHECK_EQ(a, b) TOF_CHECK_OP(a, ==, b)
#define TOF_CHECK_NE(a, b) TOF_CHECK_OP(a, !=, b)
#define TOF_CHECK_LT(a, b) TOF_CHECK_OP(a, <, b)
#define TOF_CHECK_LE(a, b) TOF_CHECK_OP(a, <=, b)
#define TOF_CHECK_GT(a, b) TOF_CHECK_OP(a, >, b)
#define TOF_CHECK_GE(a, b) TOF_CHECK_OP(a, >=, b)

#ifdef NDEBUG
// Compiled (so the operands stay valid code) but never evaluated.
#define TOF_DCHECK(cond) \
  while (false) TOF_CHECK(cond)
#define TOF_DCHECK_OP(a, op, b) \
  while (false) TOF_CHECK_OP(a, op, b)
#else
#define TOF_DCHECK(cond) TOF_CHECK(cond)
#define TOF_DCHECK_OP(a, op, b) TOF_CHECK_OP(a, op, b)
#endif
#define TOF_DCHECK_EQ(a, b) TOF_DCHECK_OP(a, ==, b)
#define TOF_DCHECK_LT(a, b) TOF_DCHECK_OP(a, <, b)
#define TOF_DCHECK_LE(a, b) TOF_DCHECK_OP(a, <=, b)
