// The paths CMake knows, in one file (tests/helpers.h says why).
namespace test {
extern const char* const kSourceDir = PHONGLAB_SOURCE_DIR;
#ifdef PHONGLAB_EXE
extern const char* const kPhonglabExe = PHONGLAB_EXE;
extern const char* const kPhonglabRawExe = PHONGLAB_RAW_EXE;
#else
extern const char* const kPhonglabExe = "";
extern const char* const kPhonglabRawExe = "";
#endif
} // namespace test
