#include "skinning/plugin/plugin_manager.h"

#include <dlfcn.h>
#include <elf.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <set>

#include "skinning/error.h"

namespace skinning {
namespace fs = std::filesystem;

namespace {

// The ELF machine this program runs on, so a library for another one is named as such.
#if defined(__x86_64__)
constexpr Elf64_Half kHostMachine = EM_X86_64;
#elif defined(__aarch64__)
constexpr Elf64_Half kHostMachine = EM_AARCH64;
#else
constexpr Elf64_Half kHostMachine = EM_NONE;  // not checked
#endif

template <class T>
bool readAt(std::ifstream& in, std::uint64_t offset, T& value) {
  in.seekg(static_cast<std::streamoff>(offset));
  in.read(reinterpret_cast<char*>(&value), sizeof value);
  return static_cast<bool>(in);
}

bool rangeFits(std::uint64_t offset, std::uint64_t size, std::uint64_t fileSize) {
  return offset <= fileSize && size <= fileSize - offset;
}

}  // namespace

std::string checkElfLibrary(const fs::path& file) {
  std::error_code ec;
  if (!fs::exists(file, ec)) return "cannot load: no such file";
  if (!fs::is_regular_file(file, ec)) return "not a regular file";
  const std::uint64_t size = fs::file_size(file, ec);
  if (ec) return "cannot read the file size: " + ec.message();
  std::ifstream in(file, std::ios::binary);
  if (!in) return "cannot open the file";
  char magic[SELFMAG] = {};
  if (size < SELFMAG || !readAt(in, 0, magic) || std::memcmp(magic, ELFMAG, SELFMAG) != 0)
    return "not an ELF shared library (bad magic number)";
  Elf64_Ehdr header{};
  if (size < sizeof header || !readAt(in, 0, header))
    return "truncated: " + std::to_string(size) + " bytes, too short for an ELF header";
  if (header.e_ident[EI_CLASS] != ELFCLASS64 || header.e_ident[EI_DATA] != ELFDATA2LSB)
    return "not a 64-bit little-endian ELF library";
  if (header.e_type != ET_DYN) return "not a shared library (ELF type " + std::to_string(header.e_type) + ")";
  if (kHostMachine != EM_NONE && header.e_machine != kHostMachine)
    return "built for another processor (ELF machine " + std::to_string(header.e_machine) + ")";
  if (header.e_phentsize != sizeof(Elf64_Phdr) || header.e_phnum == 0) return "corrupt ELF header (program headers)";
  if (!rangeFits(header.e_phoff, std::uint64_t(header.e_phnum) * sizeof(Elf64_Phdr), size))
    return "truncated: the program headers lie beyond the end of the file (" + std::to_string(size) + " bytes)";
  for (int i = 0; i < header.e_phnum; ++i) {
    Elf64_Phdr ph{};
    if (!readAt(in, header.e_phoff + std::uint64_t(i) * sizeof ph, ph)) return "cannot read program header";
    if (ph.p_type != PT_NULL && !rangeFits(ph.p_offset, ph.p_filesz, size))
      return "truncated: segment " + std::to_string(i) + " needs bytes up to " +
             std::to_string(ph.p_offset + ph.p_filesz) + ", the file has " + std::to_string(size) +
             " (an interrupted copy or install?)";
  }
  // The section headers are not needed to run, but they are the last thing a
  // linker writes: a file cut anywhere short of them is incomplete.
  if (header.e_shnum > 0 && (header.e_shentsize != sizeof(Elf64_Shdr) ||
                             !rangeFits(header.e_shoff, std::uint64_t(header.e_shnum) * sizeof(Elf64_Shdr), size)))
    return "truncated: the section headers lie beyond the end of the file (" + std::to_string(size) +
           " bytes; an interrupted copy or install?)";
  return {};
}

PluginManager::~PluginManager() {
  // Factories live in the libraries: drop them before unloading.
  registry_.handleSelectors.clear();
  registry_.weightSolvers.clear();
  registry_.deformers.clear();
  registry_.characterReaders.clear();
  registry_.characterWriters.clear();
  for (auto it = handles_.rbegin(); it != handles_.rend(); ++it) dlclose(*it);
}

std::vector<fs::path> PluginManager::defaultSearchPath() {
  std::vector<fs::path> dirs;
  if (const char* env = std::getenv("SKINNING_PLUGIN_PATH")) {
    std::string list = env;
    std::size_t start = 0;
    while (start <= list.size()) {
      std::size_t end = list.find(':', start);
      if (end == std::string::npos) end = list.size();
      if (end > start) dirs.emplace_back(list.substr(start, end - start));
      start = end + 1;
    }
  }
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    dirs.push_back(exe.parent_path() / "plugins");
    dirs.push_back(exe.parent_path());
  }
  // Installed layout: <libdir>/skinning/plugins beside libskinning_core.so (so a
  // Python interpreter or any other host finds them too).
  if (const fs::path lib = coreLibraryDirectory(); !lib.empty()) dirs.push_back(lib / "skinning" / "plugins");
#ifdef SKINNING_BUILD_PLUGIN_DIR
  dirs.emplace_back(SKINNING_BUILD_PLUGIN_DIR);
#endif
  return dirs;
}

fs::path PluginManager::coreLibraryDirectory() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<const void*>(&PluginManager::coreLibraryDirectory), &info) == 0 || !info.dli_fname)
    return {};
  std::error_code ec;
  const fs::path library = fs::weakly_canonical(info.dli_fname, ec);
  return ec ? fs::path() : library.parent_path();
}

void PluginManager::loadDefaultPaths() {
  std::set<fs::path> seen;
  for (const auto& dir : defaultSearchPath()) {
    std::error_code ec;
    const fs::path canonical = fs::weakly_canonical(dir, ec);
    if (ec || !fs::is_directory(canonical) || !seen.insert(canonical).second) continue;
    loadDirectory(canonical);
  }
}

void PluginManager::loadDirectory(const fs::path& directory) {
  std::vector<fs::path> files;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(directory, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("skinning_plugin_", 0) == 0 && entry.path().extension() == ".so") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  for (const auto& f : files) loadLibrary(f);
}

bool PluginManager::loadLibrary(const fs::path& file) {
  const std::string name = file.string();
  const std::string stem = file.filename().string();
  for (const auto& loaded : libraryFiles_) {
    if (loaded == name) return false;  // the very same file again: nothing to report
    if (fs::path(loaded).filename() == stem) {
      failures_.push_back({name, "shadowed: a library of the same file name was loaded first from " + loaded +
                                     " (earlier on the search path), which is the one used"});
      return false;
    }
  }
  // dlopen maps the file: a truncated one would load and crash later (SIGBUS).
  if (const std::string problem = checkElfLibrary(file); !problem.empty()) {
    failures_.push_back({name, problem});
    return false;
  }

  void* handle = dlopen(name.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    const char* why = dlerror();
    failures_.push_back({name, std::string("cannot load: ") + (why ? why : "unknown dlopen error")});
    return false;
  }
  using EntryFn = const PluginEntry* (*)();
  auto entryFn = reinterpret_cast<EntryFn>(dlsym(handle, SKINNING_PLUGIN_ENTRY_SYMBOL));
  if (!entryFn) {
    failures_.push_back({name, "not a skinning plugin: no exported '" SKINNING_PLUGIN_ENTRY_SYMBOL "' function"});
    dlclose(handle);
    return false;
  }
  const PluginEntry* entry = entryFn();
  if (!entry || entry->apiVersion != SKINNING_PLUGIN_API_VERSION) {
    failures_.push_back({name, "built against plugin API version " + std::to_string(entry ? entry->apiVersion : -1) +
                                   ", this program uses version " + std::to_string(SKINNING_PLUGIN_API_VERSION) +
                                   ": rebuild the plugin"});
    dlclose(handle);
    return false;
  }
  // Register into a scratch registry first so a failing library adds nothing.
  Registry scratch;
  scratch.currentLibrary = name;
  std::string failure;
  try {
    entry->registerPlugins(scratch);
    auto checkNew = [&](const auto& list, const auto& existing, const char* kind) {
      for (const auto& p : list.all())
        if (const auto* other = existing.find(p.name))
          throw Error(std::string(kind) + " '" + p.name + "' is already provided by " + other->library +
                      " (loaded first, earlier on the search path), which is the one used");
    };
    checkNew(scratch.handleSelectors, registry_.handleSelectors, "handle selector");
    checkNew(scratch.weightSolvers, registry_.weightSolvers, "weight solver");
    checkNew(scratch.deformers, registry_.deformers, "deformer");
    checkNew(scratch.characterReaders, registry_.characterReaders, "character reader");
    checkNew(scratch.characterWriters, registry_.characterWriters, "character writer");
  } catch (const std::exception& e) {
    failure = std::string("registration failed: ") + e.what();
  } catch (...) {
    failure = "registration failed: unknown exception";
  }
  if (!failure.empty()) {
    // Unload only here, after the exception is destroyed: its type and vtable may
    // live in the library.
    failures_.push_back({name, failure});
    scratch.handleSelectors.clear();  // their code lives in the library
    scratch.weightSolvers.clear();
    scratch.deformers.clear();
    scratch.characterReaders.clear();
    scratch.characterWriters.clear();
    dlclose(handle);
    return false;
  }
  registry_.currentLibrary = name;
  for (const auto& p : scratch.handleSelectors.all()) registry_.add(p);
  for (const auto& p : scratch.weightSolvers.all()) registry_.add(p);
  for (const auto& p : scratch.deformers.all()) registry_.add(p);
  for (const auto& p : scratch.characterReaders.all()) registry_.add(p);
  for (const auto& p : scratch.characterWriters.all()) registry_.add(p);
  handles_.push_back(handle);
  libraryFiles_.push_back(name);
  return true;
}

}  // namespace skinning
