// SDFC_API marks what libsdfc exports. The library is built with hidden
// visibility and with its static layers' symbols kept local, so these
// declarations are its whole binary interface.
#pragma once

#if defined(SDFC_BUILDING_LIBRARY)
#define SDFC_API __attribute__((visibility("default")))
#else
#define SDFC_API
#endif
