# Builds dcservo_board.ino for an ATmega328P at 16 MHz (Arduino Uno/Nano) with
# Debian's packages: arduino-core-avr (the core), gcc-avr, avr-libc.
#   make                    → $(BUILD)/dcservo_board.elf and .hex
#   make flash PORT=/dev/ttyACM0          (Uno; a Nano with the old bootloader: BAUD_UPLOAD=57600)
# Flags follow the core's platform.txt (-Os, C++11, sections for --gc-sections; no LTO). Debian's
# WString.cpp needs DECIMAL_DIG, which avr-libc's float.h lacks (the sketch uses no String).
ARDUINO_DIR ?= /usr/share/arduino/hardware/arduino/avr
CORE := $(ARDUINO_DIR)/cores/arduino
VARIANT := $(ARDUINO_DIR)/variants/standard
BUILD ?= build
MCU ?= atmega328p
F_CPU ?= 16000000L
PORT ?= /dev/ttyACM0
BAUD_UPLOAD ?= 115200
CC := avr-gcc
CXX := avr-g++
FLAGS := -mmcu=$(MCU) -DF_CPU=$(F_CPU) -DARDUINO=10816 -DARDUINO_AVR_UNO -DARDUINO_ARCH_AVR \
  -Os -g -Wall -Wextra -ffunction-sections -fdata-sections -I$(CORE) -I$(VARIANT) -I.
CFLAGS := $(FLAGS) -std=gnu11
CXXFLAGS := $(FLAGS) -std=gnu++11 -fno-exceptions -fno-threadsafe-statics -fno-rtti
CORE_C := $(filter-out %/wiring_pulse.c,$(wildcard $(CORE)/*.c))
CORE_CXX := $(wildcard $(CORE)/*.cpp)
CORE_OBJ := $(patsubst $(CORE)/%,$(BUILD)/core/%.o,$(CORE_C) $(CORE_CXX))

all: $(BUILD)/dcservo_board.hex

$(BUILD)/core/%.c.o: $(CORE)/%.c
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) -w -c $< -o $@
$(BUILD)/core/%.cpp.o: $(CORE)/%.cpp
	@mkdir -p $(dir $@)
	$(CXX) $(CXXFLAGS) -w -DDECIMAL_DIG=17 -c $< -o $@
$(BUILD)/core.a: $(CORE_OBJ)
	rm -f $@ && avr-gcc-ar rcs $@ $^
$(BUILD)/dcservo_board.o: dcservo_board.ino dcservo_board_config.h
	@mkdir -p $(BUILD)
	$(CXX) $(CXXFLAGS) -x c++ -c $< -o $@
$(BUILD)/dcservo_board.elf: $(BUILD)/dcservo_board.o $(BUILD)/core.a
	$(CC) -mmcu=$(MCU) -Os -Wl,--gc-sections -o $@ $^ -lm
	avr-size $@
$(BUILD)/dcservo_board.hex: $(BUILD)/dcservo_board.elf
	avr-objcopy -O ihex -R .eeprom $< $@

flash: $(BUILD)/dcservo_board.hex
	avrdude -p m328p -c arduino -P $(PORT) -b $(BAUD_UPLOAD) -D -U flash:w:$<:i

clean:
	rm -rf $(BUILD)
.PHONY: all flash clean
