# The AVR firmware (ATmega328P, 16 MHz), built with avr-gcc when it is installed.
find_program(AVR_GCC avr-gcc)
find_program(AVR_OBJCOPY avr-objcopy)
find_program(AVR_SIZE avr-size)
if(NOT AVR_GCC OR NOT AVR_OBJCOPY)
  message(STATUS "avr-gcc not found: the firmware is not built (./run deps installs gcc-avr avr-libc)")
  return()
endif()

set(HORMODULAR_FIRMWARE_DIR ${PROJECT_BINARY_DIR}/firmware CACHE INTERNAL "")
set(AVR_FLAGS -mmcu=atmega328p -DF_CPU=16000000UL -Os -std=gnu11 -Wall -Wextra -Werror -ffunction-sections
              -fdata-sections -Wl,--gc-sections -I${CMAKE_CURRENT_SOURCE_DIR}/common)
set(COMMON ${CMAKE_CURRENT_SOURCE_DIR}/common/parser.c ${CMAKE_CURRENT_SOURCE_DIR}/common/board.c)
file(GLOB FIRMWARE_HEADERS ${CMAKE_CURRENT_SOURCE_DIR}/common/*.h)

foreach(board master slave)
  set(sources ${CMAKE_CURRENT_SOURCE_DIR}/${board}/main.c ${COMMON})
  if(board STREQUAL "master")
    list(APPEND sources ${CMAKE_CURRENT_SOURCE_DIR}/common/uart.c)
  endif()
  set(elf ${HORMODULAR_FIRMWARE_DIR}/hormodular-${board}.elf)
  set(hex ${HORMODULAR_FIRMWARE_DIR}/hormodular-${board}.hex)
  add_custom_command(OUTPUT ${elf} ${hex}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${HORMODULAR_FIRMWARE_DIR}
    COMMAND ${AVR_GCC} ${AVR_FLAGS} -o ${elf} ${sources}
    COMMAND ${AVR_OBJCOPY} -O ihex -R .eeprom ${elf} ${hex}
    DEPENDS ${sources} ${FIRMWARE_HEADERS}
    COMMENT "avr-gcc: firmware ${board}"
    VERBATIM)
  add_custom_target(firmware-${board} ALL DEPENDS ${elf} ${hex})
  install(FILES ${elf} ${hex} DESTINATION ${CMAKE_INSTALL_DATADIR}/hormodular/firmware)
endforeach()

# The module firmware (firmware/module/, one ATmega2560 per module) with the shipped tree gaits in
# flash, built by `hormodular module-firmware` (which runs avr-gcc) so that the build and a user's
# own folder go through one path.
set(MODULE_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/module/avr_main.c ${CMAKE_CURRENT_SOURCE_DIR}/module/module.c
                   ${CMAKE_CURRENT_SOURCE_DIR}/module/frame.c)
file(GLOB MODULE_HEADERS ${CMAKE_CURRENT_SOURCE_DIR}/module/*.h)
file(GLOB SHIPPED_TREE_GAITS ${PROJECT_SOURCE_DIR}/gaits/tree/*)
set(module_hex ${HORMODULAR_FIRMWARE_DIR}/hormodular-module.hex)
set(module_elf ${HORMODULAR_FIRMWARE_DIR}/hormodular-module.elf)
add_custom_command(OUTPUT ${module_hex} ${module_elf} ${HORMODULAR_FIRMWARE_DIR}/hormodular-module.txt
  COMMAND ${CMAKE_COMMAND} -E make_directory ${HORMODULAR_FIRMWARE_DIR}
  COMMAND $<TARGET_FILE:hormodular> module-firmware --gaits ${PROJECT_SOURCE_DIR}/gaits/tree -o ${module_hex}
          --elf ${module_elf} > ${HORMODULAR_FIRMWARE_DIR}/hormodular-module.txt
  DEPENDS hormodular ${MODULE_SOURCES} ${MODULE_HEADERS} ${SHIPPED_TREE_GAITS} ${FIRMWARE_HEADERS}
  COMMENT "hormodular module-firmware: the module firmware with gaits/tree"
  VERBATIM)
add_custom_target(firmware-module ALL DEPENDS ${module_hex} ${module_elf})
install(FILES ${module_elf} ${module_hex} DESTINATION ${CMAKE_INSTALL_DATADIR}/hormodular/firmware)
install(FILES ${MODULE_SOURCES} ${MODULE_HEADERS} DESTINATION ${CMAKE_INSTALL_DATADIR}/hormodular/firmware/src/module)
install(FILES ${CMAKE_CURRENT_SOURCE_DIR}/common/protocol.h DESTINATION ${CMAKE_INSTALL_DATADIR}/hormodular/firmware/src/common)
