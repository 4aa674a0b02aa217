// Linked into every program of a DTVR_SANITIZE build (cmake/Sanitizers.cmake), never into
// a release build: dlclose does nothing, so every shared library a process loads (Open
// MPI's MCA components, PoCL's kernel libraries) stays mapped until LeakSanitizer's check
// at exit. The stacks of what those libraries leaked then name the library, and
// tests/sanitizers/lsan.supp can suppress it by name with ASan's fast (frame-pointer)
// unwinder. Without this, Open MPI's components are unloaded by MPI_Finalize, their
// frames print as "<unknown module>", and only the slow DWARF unwinder
// (fast_unwind_on_malloc=0, about three times the time of an MPI test) reaches a frame
// that names Open MPI (docs/reliability.md, "Sanitizers").
// The executable's definition comes before libc's (and ASan's interceptor) in the
// dynamic linker's search, so it is the one every library's dlclose calls reach.
extern "C" int dlclose(void* /*handle*/) { return 0; }
