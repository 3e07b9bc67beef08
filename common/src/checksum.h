// CRC-32C (Castagnoli), the checksum of the header and of every packet.
#pragma once
#include "deps.h"
namespace strata {
uint32_t crc32c(const void* data, size_t size, uint32_t crc = 0);
}
