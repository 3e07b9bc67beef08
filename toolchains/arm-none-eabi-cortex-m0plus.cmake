# Bare-metal Cortex-M0+ (ARMv6-M: no FPU, no hardware divide, no CLZ; libgcc provides
# __aeabi_uidiv, __clzsi2 and the soft-float helpers): decoder and common only (the top
# CMakeLists.txt turns the encoder, the tests and the tools off for CMAKE_SYSTEM_NAME Generic).
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)
set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
set(CMAKE_C_FLAGS_INIT "-mcpu=cortex-m0plus -mthumb -mfloat-abi=soft -ffunction-sections -fdata-sections")
set(CMAKE_CXX_FLAGS_INIT "${CMAKE_C_FLAGS_INIT} -fno-exceptions -fno-rtti")
