component dexelmill """dexel-based milling force and chatter simulation in the servo thread.

Loads a dexelmill scenario file at load time (all allocation happens there) and, every servo period,
advances the simulation by one cycle: the commanded machine position and spindle speed go in, the
deflected tool-centre position and the cutting forces come out. Wire \\fBpos-fb-x\\fR and
\\fBpos-fb-y\\fR to the joints' motor-pos-fb so that the position loop sees the process.

Load with: loadrt dexelmill scenario=/path/to/scenario.toml ; addf dexelmill.update servo-thread
(after motion-controller). Positions are in machine units; the scenario's [machine] table maps them
to the workpiece (origin, top_z, units). The depth of cut is top_z - Z; above the top nothing is cut.""";

pin in float pos_cmd_x "commanded X (machine units), e.g. joint.0.motor-pos-cmd";
pin in float pos_cmd_y "commanded Y (machine units)";
pin in float pos_cmd_z "commanded Z (machine units); depth of cut = workpiece top - Z";
pin in float spindle_rpm "spindle speed (rev/min), e.g. spindle.0.speed-out: > 0 clockwise (M3), < 0 counter-clockwise (M4); the run keeps the direction the spindle first turns in, or the scenario's spindle.direction; a reversal stops the cut (flag spindle_reversed)";
pin in bit enable "0: nothing is cut (the tool still follows the command), e.g. motion.motion-enabled";
pin in float spindle_cmd_rps "the programmed spindle speed without override (rev/s), spindle.0.speed-cmd-rps: the chatter control's reference; 0 (not connected): the control does not move the spindle";
pin in float requested_vel "the programme's path speed at feed scale 1 (machine units/s), motion.requested-vel: the adaptive feed's reference (a ramp's F is along its slope); 0 (not connected): the feed scale put out is taken as applied";
pin out float pos_fb_x "tool-centre X including the simulated deflection (machine units)";
pin out float pos_fb_y "tool-centre Y including the simulated deflection (machine units)";
pin out float force_x "force on the tool x, last process step (N)";
pin out float force_y "force on the tool y, last process step (N)";
pin out float torque "cutting torque, last process step (N m)";
pin out float force_z "axial force on the tool, + along +z (the end edges' thrust in a plunge or a ramp on a solid block, and cutting.ka) (N)";
pin out float chip_thickness_max "largest chip thickness of the teeth (m)";
pin out float depth "depth of cut the simulator was given (0 after a spindle reversal) (m)";
pin out s32 dexels "dexels (general: dexel lines) in the workpiece, all slices";
pin out bit chatter "online chatter flag: the non-synchronous vibration grows (or exceeds 30 % of the feed per tooth)";
pin out float chatter_frequency "estimated chatter frequency, 0 without chatter (rad/s)";
pin out float chatter_growth "fitted growth rate of the non-synchronous vibration, > 0 growing (1/s)";
pin out float stable_rpm "the nearest spindle speed whose critical depth exceeds the present depth by control.margin (the stability table of machine.spindle_rpm) (rev/min)";
pin out float critical_depth "critical depth of cut at the present speed, 0 without a stability table (m)";
pin out bit no_stable_rpm "no speed of machine.spindle_rpm is stable at the present depth: the programmed speed is kept";
pin out float spindle_override "spindle override the chatter control asks for (factor on the programmed speed)";
pin out s32 spindle_override_counts "the same in thousandths (e.g. for halui.spindle.0.override.counts with scale 0.001 and direct-value)";
pin out s32 speed_changes "how often the chatter control changed the spindle speed";
pin out float adaptive_feed "feed scale holding control.force_limit (LinuxCNC's adaptive feed, M52 P1); 1 without a limit";
pin out float force "mean resultant cutting force over the last period the cut repeats with (a tooth pitch; a revolution for a variable pitch or runout): the adaptive feed's measure (N)";
pin out bit table_ready "the chatter control's stability table (sdm over [machine] spindle_rpm, computed beside the servo thread from load on) is in use; before it rises the control has no stable speed and critical_depth is 0";
pin out s32 exec_time_ns "time spent in this function (ns)";
pin out s32 period_ns "measured time between calls (ns)";
pin out bit overflow "the dexel capacity was reached this cycle (the run goes on)";
pin out bit input_error "the inputs of this cycle were refused (non-finite or out of range); outputs held";
pin out bit step_too_large "a process step turned by more than the smallest tooth pitch even with simulation.max_substeps substeps: the spindle is faster than max_rpm and this cycle's force is not reliable";
pin out float max_rpm "the highest spindle speed (rev/min) whose process steps stay within the smallest tooth pitch (automatic substeps up to simulation.max_substeps)";
pin out u32 flags "flag bits of the cycle (the flag table: dexelmill/status.hpp)";
pin out bit halted "the cut halted (a halting flag: the model cannot follow what the machine did): nothing is cut from then on, the machine and its programme run on; the component says why once, at the cycle it happens";
pin out u32 bits_ux_hi "raw bits of the simulator's x input (m), high word, for bit-exact replay";
pin out u32 bits_ux_lo;
pin out u32 bits_uy_hi;
pin out u32 bits_uy_lo;
pin out u32 bits_rpm_hi;
pin out u32 bits_rpm_lo;
pin out u32 bits_depth_hi;
pin out u32 bits_depth_lo;
pin out u32 bits_fx_hi "raw bits of the force in x (N)";
pin out u32 bits_fx_lo;
pin out u32 bits_fy_hi;
pin out u32 bits_fy_lo;

option singleton yes;
option extra_setup yes;
option extra_cleanup yes;

function update fp "advance the simulation by one servo period";
license "GPL";
author "dexelmill developers";
;;

#include <string.h>
#include "dexelmill/c_api.h"

static char *scenario = "";
RTAPI_MP_STRING(scenario, "dexelmill scenario file (TOML)");

static dexelmill_handle *sim;
static long long last_call_ns;

static void split(double v, hal_u32_t *hi, hal_u32_t *lo) {
    unsigned long long b;
    memcpy(&b, &v, sizeof b);
    *hi = (hal_u32_t)(b >> 32);
    *lo = (hal_u32_t)(b & 0xffffffffu);
}

EXTRA_SETUP() {
    char error[1024];
    if (scenario == NULL || scenario[0] == 0) {
        rtapi_print_msg(RTAPI_MSG_ERR, "dexelmill: missing module parameter scenario=FILE\n");
        return -EINVAL;
    }
    sim = dexelmill_open(scenario, error, sizeof error);
    if (sim == NULL) {
        rtapi_print_msg(RTAPI_MSG_ERR, "dexelmill: %s\n", error);
        return -EINVAL;
    }
    rtapi_print_msg(RTAPI_MSG_INFO, "dexelmill: %s loaded, cycle %g s\n", scenario, dexelmill_cycle_time(sim));
    rtapi_print("dexelmill: %s\n", dexelmill_control_note(sim));
    return 0;
}

EXTRA_CLEANUP() {
    if (sim != NULL) dexelmill_close(sim);
    sim = NULL;
}

FUNCTION(update) {
    dexelmill_input in;
    dexelmill_output o;
    long long t0 = rtapi_get_time();
    period_ns = last_call_ns ? (hal_s32_t)(t0 - last_call_ns) : (hal_s32_t)period;
    last_call_ns = t0;
    in.x_cmd = pos_cmd_x;
    in.y_cmd = pos_cmd_y;
    in.z_cmd = pos_cmd_z;
    in.rpm = -spindle_rpm;  /* LinuxCNC's sign (> 0: M3, clockwise) into dexelmill's (> 0: counter-clockwise) */
    in.on = enable;
    in.rpm_programmed = 60.0 * spindle_cmd_rps;
    in.feed_programmed = requested_vel;
    dexelmill_update(sim, &in, &o);
    pos_fb_x = o.x_fb;
    pos_fb_y = o.y_fb;
    force_x = o.fx;
    force_y = o.fy;
    torque = o.tq;
    force_z = o.fz;
    chip_thickness_max = o.chip;
    depth = o.depth_used;
    dexels = (hal_s32_t)o.n_dexels;
    chatter = o.chatter_on;
    chatter_frequency = o.chatter_freq;
    chatter_growth = o.chatter_rate;
    stable_rpm = o.ctl_stable_rpm;
    critical_depth = o.ctl_critical_depth;
    no_stable_rpm = o.ctl_no_stable;
    spindle_override = o.ctl_override;
    spindle_override_counts = (hal_s32_t)(1000.0 * o.ctl_override + 0.5);
    speed_changes = o.ctl_changes;
    adaptive_feed = o.ctl_feed_scale;
    force = o.ctl_force;
    if (o.ctl_table_ready && !table_ready) {
        /* Once, the cycle the table comes into use: what it found and how long it took. */
        rtapi_print("dexelmill: %s\n", dexelmill_control_note(sim));
    }
    table_ready = o.ctl_table_ready;
    overflow = o.capacity_hit;
    input_error = o.result == 2;
    step_too_large = o.step_unreliable;
    max_rpm = o.rpm_within_pitch;
    flags = o.flag_bits;
    if (o.result == 3 && !halted) {
        /* Once, the cycle the cut halts: where and why (the programme runs on). */
        rtapi_print("dexelmill: HALTED at machine X %.4f Y %.4f Z %.4f: %s\n", pos_cmd_x, pos_cmd_y, pos_cmd_z,
                    dexelmill_halt_text(o.flag_bits));
    }
    halted = o.result == 3;
    split(o.sim_u_x, &bits_ux_hi, &bits_ux_lo);
    split(o.sim_u_y, &bits_uy_hi, &bits_uy_lo);
    split(o.sim_rpm, &bits_rpm_hi, &bits_rpm_lo);
    split(o.sim_depth, &bits_depth_hi, &bits_depth_lo);
    split(o.fx, &bits_fx_hi, &bits_fx_lo);
    split(o.fy, &bits_fy_hi, &bits_fy_lo);
    exec_time_ns = (hal_s32_t)(rtapi_get_time() - t0);
}
