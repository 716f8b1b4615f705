#pragma once

// The marks of a store file: which program wrote it and which version of the format
// (store/schema.h describes the versions).

#include <cstdint>

namespace swarmgrid {

inline constexpr int kStoreSchemaVersion = 2;               // PRAGMA user_version
inline constexpr int32_t kStoreApplicationId = 0x53475244;  // PRAGMA application_id, "SGRD"

}  // namespace swarmgrid
