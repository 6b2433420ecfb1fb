/* tests/python/heap_calls.c — an LD_PRELOAD shim for test_hil.py's no-heap check of the flight loop:
   counts the calls to malloc, calloc and realloc (operator new goes through malloc) and prints
   "heap_calls=<n>" to stderr at exit. glibc only (__libc_malloc & co.). */
#include <stddef.h>
#include <stdio.h>
extern void* __libc_malloc(size_t);
extern void* __libc_calloc(size_t, size_t);
extern void* __libc_realloc(void*, size_t);
static unsigned long calls;
void* malloc(size_t n) { ++calls; return __libc_malloc(n); }
void* calloc(size_t a, size_t b) { ++calls; return __libc_calloc(a, b); }
void* realloc(void* p, size_t n) { ++calls; return __libc_realloc(p, n); }
__attribute__((destructor)) static void report(void) {
  const unsigned long n = calls;
  fprintf(stderr, "heap_calls=%lu\n", n);
}
