# Writes a C file that holds a binary file as a const array in section .strata_stream.
# Usage: cmake -DIN=<file> -DOUT=<file.c> -P embed.cmake
file(READ ${IN} hex HEX)
string(LENGTH "${hex}" n)
math(EXPR bytes "${n} / 2")
string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1," body "${hex}")
string(REGEX REPLACE "((0x..,){24})" "\\1\n  " body "${body}")
file(WRITE ${OUT} "/* Generated from ${IN} by embed.cmake. */\n#include <stddef.h>\n"
  "__attribute__((section(\".strata_stream\"), aligned(16)))\n"
  "const unsigned char strata_embedded_stream[${bytes}] = {\n  ${body}\n};\n"
  "const size_t strata_embedded_stream_size = ${bytes};\n")
