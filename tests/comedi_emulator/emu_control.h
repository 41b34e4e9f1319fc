/* The emulator's own controls, for tests in the process it is preloaded into (found with
 * dlsym(RTLD_DEFAULT, ...): a binary run without the emulator has none and says so). */
#pragma once

#include <comedilib.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Rebuilds every device from the environment; `faults` replaces SHAKE_EMU_FAULTS (null:
 * keep the environment's). Close every device first. */
typedef void (*shake_emu_reset_fn)(const char* faults);
/* Adds one fault, in SHAKE_EMU_FAULTS's syntax ("fail_ioctl=/dev/comedi2@0"). */
typedef void (*shake_emu_fault_fn)(const char* fault);
/* Pin voltage of an analogue channel (set an input; read an output as last written). */
typedef void (*shake_emu_set_volts_fn)(const char* dev, unsigned sub, unsigned chan, double v);
typedef double (*shake_emu_volts_fn)(const char* dev, unsigned sub, unsigned chan);
/* Level (0/1) of a digital line; set drives an input line. */
typedef void (*shake_emu_set_line_fn)(const char* dev, unsigned sub, unsigned chan, int level);
typedef int (*shake_emu_line_fn)(const char* dev, unsigned sub, unsigned chan);
/* Calls into the device: 0 instruction lists, 1 per-channel calls, 2 instructions, 3 opens,
 * 4 scans of the hardware-timed command, 5 commands started. */
typedef unsigned long (*shake_emu_count_fn)(const char* dev, int what);
/* The device's running command as the board took it, its channel list into `chanlist` (at
 * most `max`): the list's length, or -1 when no command runs. */
typedef int (*shake_emu_command_fn)(const char* dev, comedi_cmd* cmd, unsigned* chanlist,
                                    unsigned max);
/* The plant's tick (-1 without a plant). */
typedef long (*shake_emu_tick_fn)(void);
/* The watchdog relay on the heartbeat line: 1 energised, 0 dropped, -1 none configured. */
typedef int (*shake_emu_relay_fn)(void);
/* What comedi_calibrate --save-file FILE (a caldac board) or comedi_soft_calibrate --save-file
 * FILE (a soft-calibrated one) would write for the device `dev`: 0, or -1 when the device is
 * not emulated, needs no calibration or FILE cannot be written. */
typedef int (*shake_emu_save_calibration_fn)(const char* dev, const char* file);

#ifdef __cplusplus
}
#endif
