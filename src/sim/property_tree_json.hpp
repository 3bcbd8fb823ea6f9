// Boost.PropertyTree's JSON parser, included without the #pragma message about Boost.Bind's global
// placeholders (internal to src/sim and its tests, not installed; the one place that includes it).
//
// Why: up to Boost 1.75, boost/property_tree/json_parser/detail/parser.hpp includes the deprecated
// <boost/bind.hpp> (which prints the message) and names the placeholder `_1` unqualified, so it needs the
// placeholders in the global namespace. Including <boost/bind/bind.hpp> first does not help: that header
// has its own include guard and keeps the placeholders in boost::placeholders, where the parser does not
// look. The parser was fixed upstream (boostorg/property_tree#50, in Boost 1.76); for the older ones
// BOOST_BIND_GLOBAL_PLACEHOLDERS is Boost.Bind's documented switch for exactly this case: it keeps the
// global placeholders the parser relies on and drops the message. Defined here only, never for other code.
#pragma once

#include <boost/version.hpp>

#if BOOST_VERSION < 107600 && !defined(BOOST_BIND_GLOBAL_PLACEHOLDERS)
#define BOOST_BIND_GLOBAL_PLACEHOLDERS
#endif

#include <boost/property_tree/json_parser.hpp>
