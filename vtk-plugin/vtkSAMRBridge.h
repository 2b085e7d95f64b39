/**
 * The cxx-generated bridge header (rust::*, samrcxx::*), included with hidden visibility so
 * that the bridge's inline code stays out of the module's exports. Private: not wrapped,
 * not installed; every samrvis source includes the bridge through this header.
 */
#ifndef vtkSAMRBridge_h
#define vtkSAMRBridge_h

// The standard headers the bridge header includes, first declared here with default
// visibility: declared first inside the hidden region, their C library functions (strtoul,
// getenv, errno…) would be hidden references that the link cannot resolve.
#include <algorithm>
#include <array>
#include <cassert>
#include <cerrno>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <initializer_list>
#include <iterator>
#include <new>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

// Keep the bridge's inline code (rust::*, samrcxx::*) out of the module's exports.
#if defined(__GNUC__)
#pragma GCC visibility push(hidden)
#endif
#include "samr-cxx/src/lib.rs.h" // rust::Box, samrcxx::SamrHierarchy
#if defined(__GNUC__)
#pragma GCC visibility pop
#endif

#endif
// VTK-HeaderTest-Exclude: vtkSAMRBridge.h
