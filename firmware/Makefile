# dompi chassis firmware.
#   make            cross-compile build/arm/chassis.elf and .bin for the STM32F407, print sizes
#   make test       build and run the host unit tests of core/ under ASan + UBSan
#   make host-lib   build/host/libchassis_core.so: the core for the simulated base
#   make pack-tool  build/host/pack_tool: the generated pack functions, for the Python cross-check
# The CAN code is generated from can/chassis.dbc by cantools at build time (never committed).

PYTHON ?= $(if $(wildcard ../.venv/bin/python),../.venv/bin/python,python3)
BUILD  := build
GEN    := $(BUILD)/gen
DBC    := can/chassis.dbc

CORE_SRC := $(wildcard core/*.c) $(GEN)/chassis_can.c
CORE_HDR := $(wildcard core/*.h) $(GEN)/chassis_can.h
WARN     := -std=c11 -Wall -Wextra -Werror -Wshadow
INC      := -Icore -I$(GEN)

HOST_CC     ?= cc
HOST_CFLAGS := $(WARN) $(INC) -O1 -g -fno-omit-frame-pointer -fsanitize=address,undefined -fno-sanitize-recover=all
TEST_SRC    := $(wildcard tests/test_*.c) tests/plant.c

ARM_PREFIX ?= arm-none-eabi-
ARM_CC     := $(ARM_PREFIX)gcc
ARM_FLAGS  := -mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16
ARM_CFLAGS := $(WARN) $(INC) -Iboard/stm32f407 $(ARM_FLAGS) -Os -g -ffunction-sections -fdata-sections \
              -ffreestanding
ARM_LDFLAGS := $(ARM_FLAGS) -Tboard/stm32f407/stm32f407.ld -nostartfiles -Wl,--gc-sections \
               -Wl,-Map=$(BUILD)/arm/chassis.map --specs=nano.specs --specs=nosys.specs
BOARD_SRC := $(wildcard board/stm32f407/*.c)

.PHONY: all test host-lib pack-tool clean
all: $(BUILD)/arm/chassis.bin
	@$(ARM_PREFIX)size $(BUILD)/arm/chassis.elf
	@$(PYTHON) tools/size_report.py $(BUILD)/arm/chassis.elf $(ARM_PREFIX)size

$(GEN)/chassis_can.c $(GEN)/chassis_can.h: $(DBC)
	@mkdir -p $(GEN)
	$(PYTHON) -m cantools generate_c_source --database-name chassis_can --no-floating-point-numbers -o $(GEN) $(DBC) >/dev/null

$(BUILD)/host/test_core: $(CORE_SRC) $(CORE_HDR) $(TEST_SRC) tests/check.h tests/plant.h
	@mkdir -p $(@D)
	$(HOST_CC) $(HOST_CFLAGS) -Itests $(CORE_SRC) $(TEST_SRC) -lm -o $@

test: $(BUILD)/host/test_core
	ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 ./$(BUILD)/host/test_core

host-lib: $(BUILD)/host/libchassis_core.so
$(BUILD)/host/libchassis_core.so: $(CORE_SRC) $(CORE_HDR)
	@mkdir -p $(@D)
	$(HOST_CC) $(WARN) $(INC) -O2 -fPIC -shared $(CORE_SRC) -lm -o $@

pack-tool: $(BUILD)/host/pack_tool
$(BUILD)/host/pack_tool: tools/pack_tool.c $(GEN)/chassis_can.c $(GEN)/chassis_can.h
	@mkdir -p $(@D)
	$(HOST_CC) $(WARN) $(INC) -O1 -fsanitize=address,undefined tools/pack_tool.c $(GEN)/chassis_can.c -o $@

$(BUILD)/arm/chassis.elf: $(CORE_SRC) $(CORE_HDR) $(BOARD_SRC) $(wildcard board/stm32f407/*.h) board/stm32f407/stm32f407.ld
	@mkdir -p $(@D)
	$(ARM_CC) $(ARM_CFLAGS) $(CORE_SRC) $(BOARD_SRC) $(ARM_LDFLAGS) -lm -o $@

$(BUILD)/arm/chassis.bin: $(BUILD)/arm/chassis.elf
	$(ARM_PREFIX)objcopy -O binary $< $@

clean:
	rm -rf $(BUILD)
