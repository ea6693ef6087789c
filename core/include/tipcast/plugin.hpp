// Kept so that code written against ABI 2 paths still finds the header; the plugin SDK
// lives in tipcast/sdk/ (docs/plugin-sdk.md).
#pragma once

#include "tipcast/sdk/plugin.hpp"
