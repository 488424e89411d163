#include "alloc_counter.hpp"

#include <cerrno>
#include <cstddef>
#include <cstdlib>

namespace {
thread_local bool g_counting = false;
thread_local std::uint64_t g_allocs = 0;
thread_local std::uint64_t g_bytes = 0;

inline void note(std::size_t n) noexcept {
  if (g_counting) {
    ++g_allocs;
    g_bytes += n;
  }
}
}  // namespace

#if defined(__SANITIZE_ADDRESS__)
// GCC 12 ships the hook in its ASan runtime but not <sanitizer/allocator_interface.h>.
extern "C" int __sanitizer_install_malloc_and_free_hooks(
    void (*malloc_hook)(const volatile void*, std::size_t), void (*free_hook)(const volatile void*));
namespace {
void malloc_hook(const volatile void*, std::size_t n) { note(n); }
void free_hook(const volatile void*) {}
struct HookInstaller {
  HookInstaller() { __sanitizer_install_malloc_and_free_hooks(malloc_hook, free_hook); }
} g_installer;
}  // namespace
#else
// glibc exports its allocator under __libc_* names; defining malloc & co. in the executable
// interposes them for every shared library the process loads.
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);

void* malloc(std::size_t n) {
  note(n);
  return __libc_malloc(n);
}
void* calloc(std::size_t count, std::size_t n) {
  note(count * n);
  return __libc_calloc(count, n);
}
void* realloc(void* p, std::size_t n) {
  note(n);
  return __libc_realloc(p, n);
}
void free(void* p) { __libc_free(p); }
void* memalign(std::size_t align, std::size_t n) {
  note(n);
  return __libc_memalign(align, n);
}
void* aligned_alloc(std::size_t align, std::size_t n) {
  note(n);
  return __libc_memalign(align, n);
}
int posix_memalign(void** out, std::size_t align, std::size_t n) {
  note(n);
  void* p = __libc_memalign(align, n);
  if (p == nullptr) {
    return ENOMEM;
  }
  *out = p;
  return 0;
}
}
#endif

namespace ivpf::test {

bool alloc_counting_available() {
  AllocScope probe;
  void* volatile p = std::malloc(16);
  std::free(p);
  return probe.stats().allocations == 1;
}

AllocScope::AllocScope() : start_{g_allocs, g_bytes} { g_counting = true; }

AllocScope::~AllocScope() { g_counting = false; }

AllocStats AllocScope::stats() const { return {g_allocs - start_.allocations, g_bytes - start_.bytes}; }

}  // namespace ivpf::test
