// libOccamView.so is made of the modules' archives, linked whole (cmake/install.cmake); a CMake
// library target needs one source file of its own, and this is it.
