/* A C interface to dexelmill for adapters that cannot take C++ (the LinuxCNC HAL component, an FMU).
 * dexelmill_open allocates everything; dexelmill_update never allocates, locks, prints or throws.
 * Positions are in machine units and the scenario's [machine] table maps them to the workpiece
 * (metres inside). The spindle speed comes from the CNC: where the scenario leaves automatic
 * substeps off, they are on at the smallest tooth pitch, so that no process step passes a tooth
 * (dexelmill::substep_within_pitch; `dexelmill replay` does the same). */
#ifndef DEXELMILL_C_API_H
#define DEXELMILL_C_API_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct dexelmill_handle dexelmill_handle;

/* Field names differ from the HAL pin names on purpose: halcompile defines every pin name as a
 * macro. */
typedef struct {
  double x_cmd, y_cmd, z_cmd; /* commanded position, machine units */
  double rpm;                 /* spindle speed, rev/min, signed as in every dexelmill interface:
                                 > 0 counter-clockwise seen from +z (M4), < 0 clockwise (M3); the
                                 run takes the direction it first turns in, unless the scenario
                                 fixes it. (LinuxCNC's spindle.N.speed-out has the opposite sign:
                                 the HAL component negates it.) */
  int on;                     /* 0: no cutting (depth 0); the tool still follows the command */
  double rpm_programmed;      /* rev/min, the programme's speed without override (e.g. 60 x
                                 spindle.0.speed-cmd-rps); 0: unknown, the chatter control does not
                                 move the spindle */
  double feed_programmed;     /* machine units/s, the programme's path speed at feed scale 1 (F
                                 without override along the move's XYZ direction, e.g. LinuxCNC's
                                 motion.requested-vel): the adaptive feed's reference; 0: unknown,
                                 the feed scale put out is taken as applied */
} dexelmill_input;

typedef struct {
  double x_fb, y_fb;          /* tool centre, machine units */
  double fx, fy;              /* N, force on the tool */
  double tq;                  /* N m */
  double fz;                  /* N, axial force on the tool, + along +z (the end edges' thrust on a
                                 solid block, and cutting.ka) */
  double chip;                /* m, largest chip thickness */
  double depth_used;          /* m, depth of cut */
  double chatter_freq;        /* rad/s, 0 when no chatter */
  double chatter_lvl;         /* m, RMS of the once-per-tooth third differences of the deflection */
  double chatter_rate;        /* 1/s, fitted growth rate of that vibration (> 0 growing) */
  uint32_t n_dexels;
  uint32_t flag_bits;         /* dexelmill::flag bits */
  int chatter_on;             /* online indicator */
  int capacity_hit;           /* dexel capacity reached this cycle */
  int step_unreliable;        /* a process step turned by more than the smallest tooth pitch even
                                 with simulation.max_substeps substeps (the spindle is faster than
                                 rpm_within_pitch): this cycle's force is not reliable */
  double rpm_within_pitch;    /* rev/min, the highest speed whose steps stay within the pitch */
  int result;                 /* dexelmill::Result: 0 ok, 1 capacity_reached, 2 invalid_input,
                                 3 halted (dexelmill/status.hpp, kResultTexts) */
  /* The chatter control (dexelmill::Controller): */
  double ctl_stable_rpm;      /* rev/min, the nearest stable speed at the present depth */
  double ctl_critical_depth;  /* m, at the present speed (0: no stability table) */
  double ctl_override;        /* factor on the programmed speed (1 until chatter is flagged) */
  double ctl_feed_scale;      /* factor on the feed (adaptive feed; 1 without control.force_limit) */
  double ctl_force;           /* N, resultant cutting force over about a tooth period */
  int ctl_no_stable;          /* no speed of machine.spindle_rpm is stable at the present depth */
  int ctl_changes;            /* how often the control set the override */
  int ctl_table_ready;        /* the stability table (computed in the background from
                                 dexelmill_open) is in use; 0 before: no stable speed, no critical depth */
  /* The exact inputs given to Simulator::update (metres, rev/min), for bit-exact replay. */
  double sim_u_x, sim_u_y, sim_rpm, sim_depth;  /* sim_rpm signed: > 0 counter-clockwise */
} dexelmill_output;

/* Reads the scenario file and builds the simulator; NULL on error, with the message in error. */
dexelmill_handle* dexelmill_open(const char* scenario_path, char* error, size_t error_size);
int dexelmill_update(dexelmill_handle* h, const dexelmill_input* in, dexelmill_output* out);
double dexelmill_cycle_time(const dexelmill_handle* h); /* s, dt * substeps of the scenario */
/* What the set-up found about the chatter control (the stability table, or why there is none), and
 * how long the table took. The table is computed on a thread of its own from dexelmill_open on (it
 * takes seconds to minutes with many modes and speeds); until it is ready the note says so and
 * the control has no table (ctl_table_ready = 0). */
const char* dexelmill_control_note(const dexelmill_handle* h);
/* The name and meaning of the lowest halting flag among `bits` (dexelmill/status.hpp's table;
 * static text, no allocation: callable in the servo thread), or "" when none of them halts. */
const char* dexelmill_halt_text(uint32_t bits);
/* 1 once the stability table's computation has ended (its note is final), else 0. */
int dexelmill_control_ready(const dexelmill_handle* h);
void dexelmill_close(dexelmill_handle* h);

#ifdef __cplusplus
}
#endif

#endif
