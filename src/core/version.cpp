#include "occamview/core/version.h"

#ifndef OCCAMVIEW_VERSION
#define OCCAMVIEW_VERSION "0.0.0"
#endif

namespace occamview {

const char* libraryVersion() { return OCCAMVIEW_VERSION; }

}  // namespace occamview
