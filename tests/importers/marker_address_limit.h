#pragma once
// For the marker reader tests: runs a reader in a forked child under a small address-space limit
// (RLIMIT_AS), so a reader that allocated from a count a crafted file claims fails there with
// std::bad_alloc instead of getting away with it on a machine with memory to spare.

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstddef>
#include <cstdio>
#include <cstring>
#include <exception>
#include <fstream>
#include <functional>
#include <new>
#include <ostream>
#include <string>

#include "core/errors.h"

namespace glovebake::testing {

// AddressSanitizer reserves terabytes of shadow memory up front: under it no limit can be set,
// and the tests using this skip.
#if defined(__SANITIZE_ADDRESS__)
inline constexpr bool kAddressSanitizer = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
inline constexpr bool kAddressSanitizer = true;
#else
inline constexpr bool kAddressSanitizer = false;
#endif
#else
inline constexpr bool kAddressSanitizer = false;
#endif

/// How the child ended, and the what() of the exception it caught (if any).
struct LimitedRun {
  enum class Outcome { kReturned, kInputError, kBadAlloc, kOtherException, kNoLimit, kCrashed };
  Outcome outcome = Outcome::kCrashed;
  std::string message;
};

inline std::ostream& operator<<(std::ostream& out, LimitedRun::Outcome outcome) {
  constexpr const char* kNames[] = {"returned",        "InputError", "std::bad_alloc",
                                    "other exception", "no limit",   "crashed"};
  return out << kNames[static_cast<int>(outcome)];
}

/// The address space may grow this much beyond what the child maps when the limit is set.
inline constexpr std::size_t kAddressHeadroom = std::size_t(1) << 30;  // 1 GiB

/// Bytes of address space the process maps now (/proc/self/statm, first field).
inline std::size_t mapped_bytes() {
  std::ifstream statm("/proc/self/statm");
  std::size_t pages = 0;
  statm >> pages;
  return pages * static_cast<std::size_t>(::sysconf(_SC_PAGESIZE));
}

/// Runs `body` in a forked child whose address space is limited to what it already maps (the
/// test binary's libraries and heap) plus kAddressHeadroom.
inline LimitedRun run_with_address_limit(const std::function<void()>& body) {
  int fds[2];
  if (::pipe(fds) != 0) return {LimitedRun::Outcome::kCrashed, "pipe failed"};
  std::fflush(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) return {LimitedRun::Outcome::kCrashed, "fork failed"};
  if (pid == 0) {
    ::close(fds[0]);
    auto report = [&](LimitedRun::Outcome outcome, const char* text) {
      for (std::size_t done = 0, n = std::strlen(text); done < n;) {
        const ssize_t wrote = ::write(fds[1], text + done, n - done);
        if (wrote <= 0) break;
        done += static_cast<std::size_t>(wrote);
      }
      ::_exit(static_cast<int>(outcome));
    };
    rlimit limit{};
    limit.rlim_cur = limit.rlim_max = mapped_bytes() + kAddressHeadroom;
    if (::setrlimit(RLIMIT_AS, &limit) != 0) report(LimitedRun::Outcome::kNoLimit, "setrlimit");
    try {
      body();
      report(LimitedRun::Outcome::kReturned, "");
    } catch (const InputError& e) {
      report(LimitedRun::Outcome::kInputError, e.what());
    } catch (const std::bad_alloc& e) {
      report(LimitedRun::Outcome::kBadAlloc, e.what());
    } catch (const std::exception& e) {
      report(LimitedRun::Outcome::kOtherException, e.what());
    }
  }
  ::close(fds[1]);
  LimitedRun run;
  char buffer[4096];
  for (ssize_t n; (n = ::read(fds[0], buffer, sizeof buffer)) > 0;) run.message.append(buffer, n);
  ::close(fds[0]);
  int status = 0;
  if (::waitpid(pid, &status, 0) == pid && WIFEXITED(status) &&
      WEXITSTATUS(status) <= static_cast<int>(LimitedRun::Outcome::kCrashed)) {
    run.outcome = static_cast<LimitedRun::Outcome>(WEXITSTATUS(status));
  }
  return run;
}

/// The limit bites: 2 GiB cannot be allocated in the child (a check that the tests using
/// run_with_address_limit would see a reader that allocates from a claimed count).
inline bool address_limit_works() {
  const LimitedRun run = run_with_address_limit([] {
    const std::size_t size = std::size_t(2) << 30;
    char* p = new char[size];
    volatile char* touch = p;  // keeps the allocation from being elided
    touch[size - 1] = 1;
    delete[] p;
  });
  return run.outcome == LimitedRun::Outcome::kBadAlloc;
}

}  // namespace glovebake::testing
