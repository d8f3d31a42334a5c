#pragma once
// Builds the type model from Cyclone DDS type information (XTypes complete
// TypeObjects), so a recorder can handle topics whose types it was not
// compiled with.
#include <dds/dds.h>
#include <dds/ddsi/ddsi_xt_typeinfo.h>

#include <chrono>
#include <functional>

#include "armstack/dyntype/model.hpp"

namespace armstack::dyntype {

// The complete TypeObject for a (hashed) TypeIdentifier, or nullptr when it
// cannot be had. The pointer must stay valid until the conversion returns.
using TypeObjectLookup =
    std::function<const DDS_XTypes_TypeObject*(const DDS_XTypes_TypeIdentifier&)>;

// The library of the type `top` identifies (a complete, hashed identifier),
// with every type it uses; `lookup` is asked once per hashed identifier.
// Throws Error for minimal-only identifiers, failed lookups and what the
// model has no room for (unions, maps, bitsets, bitmasks, wide strings and
// characters, long double, @optional members, recursive SCC identifiers).
TypeLibrary library_from_type_objects(const DDS_XTypes_TypeIdentifier& top,
                                      const TypeObjectLookup& lookup);

// The same from a dds_typeinfo_t (dds_get_typeinfo on a local entity, or
// dds_builtintopic_get_endpoint_type_info on a DCPSPublication or
// DCPSSubscription sample), fetching the TypeObjects with dds_get_typeobj
// through `entity` (any entity of the domain, e.g. the participant). For a
// remote type Cyclone asks the remote side (type lookup): `timeout` bounds
// each of those requests. A null `info` (a peer that sends no type
// information) throws Error.
TypeLibrary library_from_typeinfo(dds_entity_t entity, const dds_typeinfo_t* info,
                                  std::chrono::nanoseconds timeout = std::chrono::seconds(1));

// The library of a local topic's, reader's or writer's own type.
TypeLibrary library_from_entity(dds_entity_t topic_reader_or_writer);

// The DDS_XTypes view of Cyclone's opaque handles (ddsi_typeinfo and
// ddsi_typeid are single-member wrappers of these; their header,
// ddsi_xt_impl.h, does not compile as C++).
const DDS_XTypes_TypeInformation& xtypes_view(const dds_typeinfo_t* info);
const dds_typeid_t* as_dds_typeid(const DDS_XTypes_TypeIdentifier& id);

// "complete 0a1b…" style text of an identifier, for messages.
std::string describe(const DDS_XTypes_TypeIdentifier& id);

}  // namespace armstack::dyntype
