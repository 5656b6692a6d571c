/* A C importer of dexelmill's FMUs (FMI 2.0 and 3.0 co-simulation), as a tool like FMPy or TwinCAT
 * would use them: unzip, read modelDescription.xml, dlopen the binary, drive it through doStep.
 *
 *   fmu_importer FMU 2|3 DEXELMILL_CLI EXAMPLES_DIR WORK_DIR [--sources | --rebuild]
 *
 * Checks, each against an independent path:
 *   - the archive's layout (modelDescription.xml, binaries/<platform>, sources/, resources/, documentation/);
 *   - the parameters in modelDescription.xml are exactly the key table's (`dexelmill keys --format json`);
 *   - Table 2 at 600 rpm, a = 10 mm and 30 mm, two instances stepped side by side, gives the forces and
 *     positions of `dexelmill run --exact` bit for bit (==) in every cycle;
 *   - a parameter (tool.teeth) acts as `dexelmill run --set` does;
 *   - a saved FMU state, restored (directly and through serialisation), continues bit-identically;
 *   - bad input: a parameter out of range, a wrong communication step, a non-finite input, a missing
 *     scenario file, a wrong token: the right status and a log message naming the key, never a crash;
 *   - with --sources: sources/ needs no header from outside it but the compiler's own;
 *   - with --rebuild: that, and sources/build.sh rebuilds the binary with the compiler alone, and the
 *     rebuilt binary gives the same forces (a minute of compiling: the FMI 2 and 3 sources differ in
 *     their entry points only, so CTest rebuilds one and checks the other's sources).
 * Exit code 0 when every check passes; each failure is printed. */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2.h"
#include "fmi3.h"

static int failures = 0;
#define CHECK(cond, ...)                        \
  do {                                          \
    if (!(cond)) {                              \
      ++failures;                               \
      printf("FAIL %s:%d: ", __FILE__, __LINE__); \
      printf(__VA_ARGS__);                      \
      printf("\n");                             \
    }                                           \
  } while (0)

static char last_log[4096];

static void logger2(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                    fmi2String message, ...) {
  (void)env;
  (void)name;
  (void)status;
  (void)category;
  va_list args;
  va_start(args, message);
  vsnprintf(last_log, sizeof last_log, message, args);
  va_end(args);
}
static void logger3(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category, fmi3String message) {
  (void)env;
  (void)status;
  (void)category;
  snprintf(last_log, sizeof last_log, "%s", message);
}

static int run(const char* cmd) {
  const int r = system(cmd);
  if (r != 0) printf("command failed (%d): %s\n", r, cmd);
  return r;
}

static char* read_file(const char* path) {
  FILE* f = fopen(path, "rb");
  if (f == NULL) return NULL;
  fseek(f, 0, SEEK_END);
  const long n = ftell(f);
  fseek(f, 0, SEEK_SET);
  char* s = malloc((size_t)n + 1);
  const size_t got = fread(s, 1, (size_t)n, f);
  s[got] = 0;
  fclose(f);
  return s;
}

/* The value of attribute `name` in the element starting at `p` (up to its '>'), into out. */
static int attribute(const char* p, const char* name, char* out, size_t size) {
  const char* end = strchr(p, '>');
  char pat[128];
  snprintf(pat, sizeof pat, " %s=\"", name);
  const char* a = strstr(p, pat);
  if (a == NULL || (end != NULL && a > end)) return 0;
  a += strlen(pat);
  const char* q = strchr(a, '"');
  size_t n = (size_t)(q - a);
  if (n >= size) n = size - 1;
  memcpy(out, a, n);
  out[n] = 0;
  return 1;
}

/* ---------------------------------------------------------------- the variables */

#define MAX_VARS 256
typedef struct {
  char name[128];
  unsigned vr;
  char causality[16];
  char type[16];
  int has_start;
} Var;
static Var vars[MAX_VARS];
static int nvars = 0;

static void read_variables(const char* xml, int version) {
  const char* p = strstr(xml, "<ModelVariables>");
  const char* end = strstr(xml, "</ModelVariables>");
  while (p != NULL && p < end) {
    p = strchr(p + 1, '<');
    if (p == NULL || p >= end) break;
    if (p[1] == '/') continue;
    char tag[32] = {0};
    sscanf(p + 1, "%31[A-Za-z0-9]", tag);
    if (version == 2 ? strcmp(tag, "ScalarVariable") != 0
                     : !(strcmp(tag, "Float64") == 0 || strcmp(tag, "Int32") == 0 || strcmp(tag, "Boolean") == 0 ||
                         strcmp(tag, "String") == 0)) {
      continue;
    }
    Var* v = &vars[nvars++];
    char vr[32];
    attribute(p, "name", v->name, sizeof v->name);
    attribute(p, "valueReference", vr, sizeof vr);
    v->vr = (unsigned)atoi(vr);
    attribute(p, "causality", v->causality, sizeof v->causality);
    char start[256];
    if (version == 2) {  // the type is the next element
      const char* t = strchr(p + 1, '<');
      sscanf(t + 1, "%15[A-Za-z]", v->type);
      v->has_start = attribute(t, "start", start, sizeof start);
    } else {
      snprintf(v->type, sizeof v->type, "%s", tag);
      v->has_start = attribute(p, "start", start, sizeof start);
    }
  }
}

static unsigned vr_of(const char* name) {
  for (int i = 0; i < nvars; ++i) {
    if (strcmp(vars[i].name, name) == 0) return vars[i].vr;
  }
  printf("FAIL: no variable %s in modelDescription.xml\n", name);
  ++failures;
  return 0;
}

/* The FMU parameters the key table calls for: `dexelmill keys --format json` (one field per line),
 * each key with fmu_parameter true; a pair gives name[0] and name[1]. */
static int expected_parameters(const char* json_path, char names[][128], int max) {
  FILE* f = fopen(json_path, "r");
  if (f == NULL) return -1;
  char line[2048], key[128] = "", kind[32] = "";
  int fmu = 0, n = 0;
  while (fgets(line, sizeof line, f) != NULL) {
    char* s = line;
    while (*s == ' ') ++s;
    if (strncmp(s, "\"key\": \"", 8) == 0) sscanf(s + 8, "%127[^\"]", key);
    if (strncmp(s, "\"kind\": \"", 9) == 0) sscanf(s + 9, "%31[^\"]", kind);
    if (strncmp(s, "\"fmu_parameter\": ", 17) == 0) fmu = strncmp(s + 17, "true", 4) == 0;
    if (s[0] == '}') {
      if (fmu && strcmp(kind, "pair") == 0 && n + 2 <= max) {
        snprintf(names[n++], 128, "%s[0]", key);
        snprintf(names[n++], 128, "%s[1]", key);
      } else if (fmu && n < max) {
        snprintf(names[n++], 128, "%s", key);
      }
      key[0] = kind[0] = 0;
      fmu = 0;
    }
  }
  fclose(f);
  return n;
}

/* ---------------------------------------------------------------- one API over FMI 2 and 3 */

typedef struct {
  int version;
  void* lib;
  /* FMI 2 */
  fmi2Component (*instantiate2)(fmi2String, fmi2Type, fmi2String, fmi2String, const fmi2CallbackFunctions*,
                                fmi2Boolean, fmi2Boolean);
  fmi2Status (*setup2)(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean, fmi2Real);
  fmi2Status (*enter2)(fmi2Component);
  fmi2Status (*exit2)(fmi2Component);
  fmi2Status (*set_real2)(fmi2Component, const fmi2ValueReference*, size_t, const fmi2Real*);
  fmi2Status (*set_int2)(fmi2Component, const fmi2ValueReference*, size_t, const fmi2Integer*);
  fmi2Status (*set_string2)(fmi2Component, const fmi2ValueReference*, size_t, const fmi2String*);
  fmi2Status (*get_real2)(fmi2Component, const fmi2ValueReference*, size_t, fmi2Real*);
  fmi2Status (*get_int2)(fmi2Component, const fmi2ValueReference*, size_t, fmi2Integer*);
  fmi2Status (*step2)(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean);
  fmi2Status (*set_derivatives2)(fmi2Component, const fmi2ValueReference*, size_t, const fmi2Integer*, const fmi2Real*);
  fmi2Status (*get_state2)(fmi2Component, fmi2FMUstate*);
  fmi2Status (*set_state2)(fmi2Component, fmi2FMUstate);
  fmi2Status (*free_state2)(fmi2Component, fmi2FMUstate*);
  fmi2Status (*state_size2)(fmi2Component, fmi2FMUstate, size_t*);
  fmi2Status (*serialize2)(fmi2Component, fmi2FMUstate, fmi2Byte*, size_t);
  fmi2Status (*deserialize2)(fmi2Component, const fmi2Byte*, size_t, fmi2FMUstate*);
  void (*free2)(fmi2Component);
  /* FMI 3 */
  fmi3Instance (*instantiate3)(fmi3String, fmi3String, fmi3String, fmi3Boolean, fmi3Boolean, fmi3Boolean, fmi3Boolean,
                               const fmi3ValueReference*, size_t, fmi3InstanceEnvironment, fmi3LogMessageCallback,
                               fmi3IntermediateUpdateCallback);
  fmi3Status (*enter3)(fmi3Instance, fmi3Boolean, fmi3Float64, fmi3Float64, fmi3Boolean, fmi3Float64);
  fmi3Status (*exit3)(fmi3Instance);
  fmi3Status (*set_real3)(fmi3Instance, const fmi3ValueReference*, size_t, const fmi3Float64*, size_t);
  fmi3Status (*set_int3)(fmi3Instance, const fmi3ValueReference*, size_t, const fmi3Int32*, size_t);
  fmi3Status (*set_string3)(fmi3Instance, const fmi3ValueReference*, size_t, const fmi3String*, size_t);
  fmi3Status (*get_real3)(fmi3Instance, const fmi3ValueReference*, size_t, fmi3Float64*, size_t);
  fmi3Status (*get_int3)(fmi3Instance, const fmi3ValueReference*, size_t, fmi3Int32*, size_t);
  fmi3Status (*step3)(fmi3Instance, fmi3Float64, fmi3Float64, fmi3Boolean, fmi3Boolean*, fmi3Boolean*, fmi3Boolean*,
                      fmi3Float64*);
  fmi3Status (*get_state3)(fmi3Instance, fmi3FMUState*);
  fmi3Status (*set_state3)(fmi3Instance, fmi3FMUState);
  fmi3Status (*free_state3)(fmi3Instance, fmi3FMUState*);
  fmi3Status (*state_size3)(fmi3Instance, fmi3FMUState, size_t*);
  fmi3Status (*serialize3)(fmi3Instance, fmi3FMUState, fmi3Byte*, size_t);
  fmi3Status (*deserialize3)(fmi3Instance, const fmi3Byte*, size_t, fmi3FMUState*);
  void (*free3)(fmi3Instance);
  char token[128];
  char resources[1024];
} Api;

static void* sym(Api* a, const char* name) {
  void* f = dlsym(a->lib, name);
  CHECK(f != NULL, "the binary does not export %s", name);
  return f;
}

static int load(Api* a, const char* so) {
  a->lib = dlopen(so, RTLD_NOW | RTLD_LOCAL);
  if (a->lib == NULL) {
    printf("FAIL: dlopen %s: %s\n", so, dlerror());
    ++failures;
    return 0;
  }
#define S(field, name) *(void**)(&a->field) = sym(a, name)
  if (a->version == 2) {
    S(instantiate2, "fmi2Instantiate"); S(setup2, "fmi2SetupExperiment"); S(enter2, "fmi2EnterInitializationMode");
    S(exit2, "fmi2ExitInitializationMode"); S(set_real2, "fmi2SetReal"); S(set_int2, "fmi2SetInteger");
    S(set_string2, "fmi2SetString"); S(get_real2, "fmi2GetReal"); S(get_int2, "fmi2GetInteger");
    S(step2, "fmi2DoStep"); S(set_derivatives2, "fmi2SetRealInputDerivatives"); S(get_state2, "fmi2GetFMUstate"); S(set_state2, "fmi2SetFMUstate");
    S(free_state2, "fmi2FreeFMUstate"); S(state_size2, "fmi2SerializedFMUstateSize");
    S(serialize2, "fmi2SerializeFMUstate"); S(deserialize2, "fmi2DeSerializeFMUstate"); S(free2, "fmi2FreeInstance");
  } else {
    S(instantiate3, "fmi3InstantiateCoSimulation"); S(enter3, "fmi3EnterInitializationMode");
    S(exit3, "fmi3ExitInitializationMode"); S(set_real3, "fmi3SetFloat64"); S(set_int3, "fmi3SetInt32");
    S(set_string3, "fmi3SetString"); S(get_real3, "fmi3GetFloat64"); S(get_int3, "fmi3GetInt32");
    S(step3, "fmi3DoStep"); S(get_state3, "fmi3GetFMUState"); S(set_state3, "fmi3SetFMUState");
    S(free_state3, "fmi3FreeFMUState"); S(state_size3, "fmi3SerializedFMUStateSize");
    S(serialize3, "fmi3SerializeFMUState"); S(deserialize3, "fmi3DeserializeFMUState"); S(free3, "fmi3FreeInstance");
  }
#undef S
  return failures == 0;
}

static const fmi2CallbackFunctions callbacks2 = {logger2, calloc, free, NULL, NULL};

static void* instantiate(Api* a, const char* name, const char* token) {
  if (a->version == 2) {
    char uri[1100];
    snprintf(uri, sizeof uri, "file://%s", a->resources);
    return a->instantiate2(name, fmi2CoSimulation, token, uri, &callbacks2, fmi2False, fmi2False);
  }
  return a->instantiate3(name, token, a->resources, fmi3False, fmi3False, fmi3False, fmi3False, NULL, 0, NULL, logger3,
                         NULL);
}
static int enter(Api* a, void* c) {
  if (a->version == 2) {
    if (a->setup2(c, fmi2False, 0.0, 0.0, fmi2False, 0.0) != fmi2OK) return 3;
    return a->enter2(c);
  }
  return a->enter3(c, fmi3False, 0.0, 0.0, fmi3False, 0.0);
}
static int exit_init(Api* a, void* c) { return a->version == 2 ? (int)a->exit2(c) : (int)a->exit3(c); }
static int set_real(Api* a, void* c, const char* name, double v) {
  const unsigned vr = vr_of(name);
  return a->version == 2 ? (int)a->set_real2(c, &vr, 1, &v) : (int)a->set_real3(c, &vr, 1, &v, 1);
}
static int set_int(Api* a, void* c, const char* name, int v) {
  const unsigned vr = vr_of(name);
  return a->version == 2 ? (int)a->set_int2(c, &vr, 1, &v) : (int)a->set_int3(c, &vr, 1, &v, 1);
}
static int set_string(Api* a, void* c, const char* name, const char* v) {
  const unsigned vr = vr_of(name);
  return a->version == 2 ? (int)a->set_string2(c, &vr, 1, &v) : (int)a->set_string3(c, &vr, 1, &v, 1);
}
static double get_real(Api* a, void* c, const char* name) {
  const unsigned vr = vr_of(name);
  double v = NAN;
  if (a->version == 2) a->get_real2(c, &vr, 1, &v);
  else a->get_real3(c, &vr, 1, &v, 1);
  return v;
}
static int get_int(Api* a, void* c, const char* name) {
  const unsigned vr = vr_of(name);
  int v = -1;
  if (a->version == 2) a->get_int2(c, &vr, 1, &v);
  else a->get_int3(c, &vr, 1, &v, 1);
  return v;
}
static int step(Api* a, void* c, double t, double h) {
  if (a->version == 2) return a->step2(c, t, h, fmi2True);
  fmi3Boolean e, term, early;
  double last;
  return a->step3(c, t, h, fmi3True, &e, &term, &early, &last);
}
static void* get_state(Api* a, void* c) {
  void* s = NULL;
  const int r = a->version == 2 ? (int)a->get_state2(c, &s) : (int)a->get_state3(c, &s);
  CHECK(r == 0 && s != NULL, "get FMU state: status %d", r);
  return s;
}
static int set_state(Api* a, void* c, void* s) { return a->version == 2 ? (int)a->set_state2(c, s) : (int)a->set_state3(c, s); }
static void free_state(Api* a, void* c, void* s) {
  if (a->version == 2) a->free_state2(c, &s);
  else a->free_state3(c, &s);
}
/* Serialises s and reads it back into a new state object. */
static void* reserialize(Api* a, void* c, void* s) {
  size_t n = 0;
  void* back = NULL;
  if (a->version == 2) {
    a->state_size2(c, s, &n);
    char* bytes = malloc(n);
    CHECK(a->serialize2(c, s, bytes, n) == fmi2OK, "fmi2SerializeFMUstate");
    CHECK(a->deserialize2(c, bytes, n, &back) == fmi2OK, "fmi2DeSerializeFMUstate");
    free(bytes);
  } else {
    a->state_size3(c, s, &n);
    unsigned char* bytes = malloc(n);
    CHECK(a->serialize3(c, s, bytes, n) == fmi3OK, "fmi3SerializeFMUState");
    CHECK(a->deserialize3(c, bytes, n, &back) == fmi3OK, "fmi3DeserializeFMUState");
    free(bytes);
  }
  CHECK(n > 1000, "serialized state of %zu bytes", n);
  return back;
}
static void free_instance(Api* a, void* c) {
  if (a->version == 2) a->free2(c);
  else a->free3(c);
}

/* ---------------------------------------------------------------- dexelmill run --exact */

typedef struct {
  double t, u_x, u_y, x, y, fx, fy;
} Row;

static Row* read_csv(const char* path, int* n) {
  FILE* f = fopen(path, "r");
  if (f == NULL) return NULL;
  char line[1024];
  int cap = 1024;
  Row* rows = malloc(sizeof(Row) * (size_t)cap);
  *n = 0;
  if (fgets(line, sizeof line, f) == NULL) return rows;  // header
  while (fgets(line, sizeof line, f) != NULL) {
    if (*n == cap) rows = realloc(rows, sizeof(Row) * (size_t)(cap *= 2));
    Row* r = &rows[*n];
    if (sscanf(line, "%lf,%lf,%lf,%lf,%lf,%lf,%lf", &r->t, &r->u_x, &r->u_y, &r->x, &r->y, &r->fx, &r->fy) == 7) ++*n;
  }
  fclose(f);
  return rows;
}

static Row* reference(const char* cli, const char* examples, const char* work, const char* name, const char* sets,
                      int* n) {
  char cmd[4096], csv[2048];
  // The FMU's inputs command the path: workpiece.model = "auto" is the general workpiece there.
  snprintf(cmd, sizeof cmd,
           "%s run %s/table2.toml --set 'workpiece.model=\"general\"' %s --exact --no-plot --out %s/%s > %s/%s.log 2>&1",
           cli, examples, sets, work, name, work, name);
  if (run(cmd) != 0) return NULL;
  snprintf(csv, sizeof csv, "%s/%s/timeseries.csv", work, name);
  return read_csv(csv, n);
}

/* ---------------------------------------------------------------- the checks */

/* Table 2 at 600 rpm, a = 10 and 30 mm, two instances side by side; a state saved at `save_at`
 * cycles and restored at `restore_at` must continue the same. Returns the cycles compared. */
// check_state: also the FMU state and the chatter levels (a whole run).
/* tolerance: 0 for bit-identical forces and positions (the packaged binary and its rebuild with the
 * project's flags), else the largest difference allowed, relative to the cut's force peak. */
static int table2(Api* a, const char* examples, Row* ref10, int n10, Row* ref30, int n30, int check_state,
                  double tolerance) {
  void* c[2] = {instantiate(a, "a10", a->token), instantiate(a, "a30", a->token)};
  const Row* ref[2] = {ref10, ref30};
  const double depth[2] = {0.01, 0.03};
  char file[2048];
  snprintf(file, sizeof file, "%s/table2.toml", examples);
  for (int k = 0; k < 2; ++k) {
    CHECK(c[k] != NULL, "instantiate: %s", last_log);
    if (c[k] == NULL) return 0;
    CHECK(enter(a, c[k]) == 0, "enter initialization: %s", last_log);
    // The first by its absolute path, the second by a name relative to the FMU's resources/.
    CHECK(set_string(a, c[k], "scenario_file", k == 0 ? file : "table2.toml") == 0, "scenario_file: %s", last_log);
    set_real(a, c[k], "spindle_rpm", 600.0);
    set_real(a, c[k], "depth", depth[k]);
    set_real(a, c[k], "u_x", ref[k][0].u_x);
    set_real(a, c[k], "u_y", ref[k][0].u_y);
    CHECK(exit_init(a, c[k]) == 0, "exit initialization: %s", last_log);
  }
  const int n = n10 < n30 ? n10 : n30;
  const double h = ref10[1].t;  // one cycle
  int differ[2] = {0, 0};
  double worst[2] = {0, 0}, peak[2] = {0, 0};
  void* saved = NULL;
  const int save_at = n / 2, restore_at = 3 * n / 4;
  double fx_after_save[2] = {0, 0};
  for (int i = 1; i < n; ++i) {
    for (int k = 0; k < 2; ++k) {
      set_real(a, c[k], "u_x", ref[k][i].u_x);
      set_real(a, c[k], "u_y", ref[k][i].u_y);
      const int s = step(a, c[k], ref[k][i - 1].t, h);
      if (s != 0) {
        CHECK(0, "doStep at t = %g: status %d: %s", ref[k][i - 1].t, s, last_log);
        return 0;
      }
      const double fx = get_real(a, c[k], "fx"), fy = get_real(a, c[k], "fy");
      const double x = get_real(a, c[k], "x"), y = get_real(a, c[k], "y");
      const double d = fmax(fabs(fx - ref[k][i].fx), fabs(fy - ref[k][i].fy));
      worst[k] = fmax(worst[k], d);
      peak[k] = fmax(peak[k], fmax(fabs(ref[k][i].fx), fabs(ref[k][i].fy)));
      if (fx != ref[k][i].fx || fy != ref[k][i].fy || x != ref[k][i].x || y != ref[k][i].y) {
        if (differ[k]++ == 0 && tolerance == 0.0) {
          printf("a = %g mm, cycle %d: FMU fx %.17g fy %.17g x %.17g, run %.17g %.17g %.17g\n", depth[k] * 1e3, i, fx, fy, x,
                 ref[k][i].fx, ref[k][i].fy, ref[k][i].x);
        }
      }
    }
    if (check_state && i == save_at) saved = get_state(a, c[1]);
    if (check_state && i == save_at + 1) fx_after_save[1] = get_real(a, c[1], "fx");
    if (check_state && i == restore_at && saved != NULL) {
      // Back to the saved cycle: the next step gives the same force as it did then, and the run
      // continues from there to the end identically (the loop goes on comparing with the reference).
      CHECK(set_state(a, c[1], saved) == 0, "set FMU state: %s", last_log);
      set_real(a, c[1], "u_x", ref[1][save_at + 1].u_x);
      set_real(a, c[1], "u_y", ref[1][save_at + 1].u_y);
      CHECK(step(a, c[1], ref[1][save_at].t, h) == 0, "doStep after restore: %s", last_log);
      CHECK(get_real(a, c[1], "fx") == fx_after_save[1], "restored state: fx %.17g, first time %.17g",
            get_real(a, c[1], "fx"), fx_after_save[1]);
      // Through serialisation, back to the saved cycle again, then forward to where the loop is.
      void* again = reserialize(a, c[1], saved);
      CHECK(set_state(a, c[1], again) == 0, "set deserialized FMU state: %s", last_log);
      for (int j = save_at + 1; j <= restore_at; ++j) {
        set_real(a, c[1], "u_x", ref[1][j].u_x);
        set_real(a, c[1], "u_y", ref[1][j].u_y);
        step(a, c[1], ref[1][j - 1].t, h);
      }
      CHECK(get_real(a, c[1], "fx") == ref[1][restore_at].fx, "after the deserialized state: fx %.17g, run %.17g",
            get_real(a, c[1], "fx"), ref[1][restore_at].fx);
      free_state(a, c[1], again);
      free_state(a, c[1], saved);
      saved = NULL;
    }
  }
  if (tolerance == 0.0) {
    CHECK(differ[0] == 0, "a = 10 mm: %d of %d cycles differ from dexelmill run", differ[0], n - 1);
    CHECK(differ[1] == 0, "a = 30 mm: %d of %d cycles differ from dexelmill run", differ[1], n - 1);
  } else {
    for (int k = 0; k < 2; ++k) {
      printf("a = %g mm: %d of %d cycles differ, the largest by %.3g N (%.3g of the peak %.1f N)\n", depth[k] * 1e3,
             differ[k], n - 1, worst[k], worst[k] / peak[k], peak[k]);
      CHECK(worst[k] <= tolerance * peak[k], "a = %g mm: the largest difference %.3g N exceeds %.3g of the peak",
            depth[k] * 1e3, worst[k], tolerance);
    }
  }
  CHECK(get_int(a, c[1], "flags") == 0 && get_int(a, c[0], "flags") == 0, "flags %d %d", get_int(a, c[0], "flags"),
        get_int(a, c[1], "flags"));
  // The 30 mm cut chatters (the paper's Fig. 14), 10 mm does not: the once-per-tooth vibration the
  // online monitor reports is far larger (a factor 10 is a loose floor: the stable cut's level is
  // the forced response's residue).
  const double level10 = get_real(a, c[0], "chatter_level"), level30 = get_real(a, c[1], "chatter_level");
  CHECK(!check_state || (level30 > 10.0 * level10 && level30 > 0.0), "chatter_level %g m at 10 mm, %g m at 30 mm", level10, level30);
  printf("FMI %d: Table 2 at 600 rpm, a = 10 and 30 mm: %d cycles each, %s dexelmill run%s\n", a->version, n - 1,
         tolerance == 0.0 ? "identical to" : "within the tolerance of",
         check_state ? "; state saved, restored and deserialized: identical continuation" : "");
  free_instance(a, c[0]);
  free_instance(a, c[1]);
  return n - 1;
}

static void parameter_acts_as_set(Api* a, const char* cli, const char* examples, const char* work) {
  int n = 0;
  Row* ref = reference(cli, examples, work, "teeth8", "--set spindle.rpm=600 --set tool.teeth=8 --set simulation.duration=0.6", &n);
  CHECK(ref != NULL && n > 100, "reference run with tool.teeth = 8");
  if (ref == NULL) return;
  void* c = instantiate(a, "teeth8", a->token);
  enter(a, c);
  set_string(a, c, "scenario_file", "table2.toml");
  CHECK(set_int(a, c, "tool.teeth", 8) == 0, "tool.teeth = 8: %s", last_log);
  set_real(a, c, "spindle_rpm", 600.0);
  set_real(a, c, "depth", 0.01);
  set_real(a, c, "u_x", ref[0].u_x);
  set_real(a, c, "u_y", ref[0].u_y);
  CHECK(exit_init(a, c) == 0, "exit initialization: %s", last_log);
  int differ = 0;
  for (int i = 1; i < n; ++i) {
    set_real(a, c, "u_x", ref[i].u_x);
    set_real(a, c, "u_y", ref[i].u_y);
    step(a, c, ref[i - 1].t, ref[1].t);
    differ += get_real(a, c, "fx") != ref[i].fx || get_real(a, c, "fy") != ref[i].fy;
  }
  CHECK(differ == 0, "parameter tool.teeth = 8: %d of %d cycles differ from dexelmill run --set tool.teeth=8", differ, n - 1);
  free_instance(a, c);
  free(ref);
}

static void bad_input(Api* a) {
  // A wrong token: no instance, a message.
  last_log[0] = 0;
  CHECK(instantiate(a, "wrong", "{00000000-0000-0000-0000-000000000000}") == NULL, "instantiated with a wrong token");
  CHECK(strstr(last_log, "does not match") != NULL, "wrong token: log \"%s\"", last_log);

  void* c = instantiate(a, "bad", a->token);
  enter(a, c);
  // A parameter out of range: an error naming the key and the range; the value is not taken.
  CHECK(set_real(a, c, "tool.radius", 0.0) == 3, "tool.radius = 0 accepted");
  CHECK(strstr(last_log, "tool.radius = 0 is out of range: allowed [1e-06, 1] m") != NULL, "log \"%s\"", last_log);
  CHECK(set_int(a, c, "tool.teeth", 33) == 3 && strstr(last_log, "tool.teeth") != NULL, "tool.teeth = 33: \"%s\"", last_log);
  CHECK(set_string(a, c, "structure.model", "stiff") == 3 && strstr(last_log, "\"rigid\", \"sdof-x\", \"modal\"") != NULL,
        "structure.model = stiff: \"%s\"", last_log);
  CHECK(set_real(a, c, "fx", 1.0) == 3 && strstr(last_log, "output") != NULL, "setting an output: \"%s\"", last_log);
  // A missing scenario file: exit initialization fails with the file named.
  set_string(a, c, "scenario_file", "/nonexistent/dexelmill.toml");
  CHECK(exit_init(a, c) == 3 && strstr(last_log, "/nonexistent/dexelmill.toml: cannot open") != NULL,
        "missing scenario file: \"%s\"", last_log);
  free_instance(a, c);

  // The default scenario (resources/default.toml, Table 1: dt = 1 ms, one substep).
  c = instantiate(a, "steps", a->token);
  enter(a, c);
  CHECK(exit_init(a, c) == 0, "default scenario: %s", last_log);
  CHECK(step(a, c, 0.0, 0.0015) == 3 && strstr(last_log, "not a whole multiple of the cycle time") != NULL,
        "h = 1.5 cycles: \"%s\"", last_log);
  CHECK(step(a, c, 0.0, 0.003) == 0, "h = 3 cycles (substeps of the communication step): %s", last_log);
  CHECK(step(a, c, 0.0, 0.001) == 3 && strstr(last_log, "the FMU is at 0.003") != NULL, "wrong time: \"%s\"", last_log);
  // A parameter after initialization: refused.
  CHECK(set_real(a, c, "tool.radius", 0.02) == 3 && strstr(last_log, "fixed parameter") != NULL, "\"%s\"", last_log);
  // A non-finite input: a warning, the input-refused flag, the outputs held.
  const double x_before = get_real(a, c, "x");
  set_real(a, c, "u_x", NAN);
  CHECK(step(a, c, 0.003, 0.001) == 1, "NaN input: status not fmiWarning: %s", last_log);
  CHECK((get_int(a, c, "flags") & 2) != 0, "NaN input: flags %d lack input refused (2)", get_int(a, c, "flags"));
  CHECK(get_real(a, c, "x") == x_before, "NaN input: x %.17g, before %.17g", get_real(a, c, "x"), x_before);
  CHECK(strstr(last_log, "refused") != NULL, "NaN input: log \"%s\"", last_log);
  set_real(a, c, "u_x", x_before);
  CHECK(step(a, c, 0.004, 0.001) == 0, "a valid input after the NaN: %s", last_log);
  free_instance(a, c);
  printf("FMI %d: bad input refused with messages (token, ranges, choice, output, file, step size, time, NaN)\n", a->version);
}


/* ---------------------------------------------------------------- the co-simulation's semantics */

/* table2.toml on a rigid structure (a parameter set to its start value, structure.model = "rigid",
 * does not override the file), written into the work directory. */
static char rigid_file[2048];

/* An instance of table2.toml (rigid: rigid_file) at `rpm` and `depth` with input_timing `timing`;
 * the position is left to the scenario's path.start (the FMU places the tool there). */
static void* open_table2(Api* a, const char* name, double rpm, double depth, const char* timing, int rigid,
                         int max_substeps) {
  void* c = instantiate(a, name, a->token);
  CHECK(c != NULL, "instantiate %s: %s", name, last_log);
  if (c == NULL) return NULL;
  enter(a, c);
  set_string(a, c, "scenario_file", rigid ? rigid_file : "table2.toml");
  CHECK(set_string(a, c, "input_timing", timing) == 0, "input_timing = %s: %s", timing, last_log);
  if (max_substeps > 0) CHECK(set_int(a, c, "simulation.max_substeps", max_substeps) == 0, "max_substeps: %s", last_log);
  set_real(a, c, "spindle_rpm", rpm);
  set_real(a, c, "depth", depth);
  CHECK(exit_init(a, c) == 0, "exit initialization of %s: %s", name, last_log);
  return c;
}

static double hypot2(double x, double y) { return sqrt(x * x + y * y); }

/* FMI 3 requires exactly one independent variable (FMPy refused the FMU without it); it has no
 * start value, it cannot be set, and it reads the FMU's time. */
static void independent_variable(Api* a) {
  int n = 0;
  const Var* t = NULL;
  for (int i = 0; i < nvars; ++i) {
    if (strcmp(vars[i].causality, "independent") == 0) {
      ++n;
      t = &vars[i];
    }
  }
  CHECK(n == 1, "%d variables with causality=\"independent\" (exactly one is required)", n);
  if (t == NULL) return;
  CHECK(strcmp(t->name, "time") == 0 && !t->has_start &&
            strcmp(t->type, a->version == 2 ? "Real" : "Float64") == 0,
        "independent variable %s of type %s, start given %d", t->name, t->type, t->has_start);
  void* c = instantiate(a, "time", a->token);
  enter(a, c);
  CHECK(exit_init(a, c) == 0, "default scenario: %s", last_log);
  CHECK(step(a, c, 0.0, 0.003) == 0, "three cycles: %s", last_log);
  CHECK(get_real(a, c, "time") == 0.003, "time %.17g after a step to 0.003 s", get_real(a, c, "time"));
  CHECK(set_real(a, c, "time", 1.0) == 3 && strstr(last_log, "independent variable") != NULL,
        "setting time: \"%s\"", last_log);
  free_instance(a, c);
  printf("FMI %d: one independent variable (time, no start, not settable, = the FMU's time)\n", a->version);
}

/* A communication step of zero or less is refused (the standard: > 0) and advances nothing: the
 * run afterwards is identical to a fresh instance's. */
static void zero_step(Api* a) {
  void* c[2] = {instantiate(a, "zero", a->token), instantiate(a, "fresh", a->token)};
  for (int k = 0; k < 2; ++k) {
    enter(a, c[k]);
    CHECK(exit_init(a, c[k]) == 0, "default scenario: %s", last_log);
  }
  for (int k = 0; k < 3; ++k) {
    CHECK(step(a, c[0], 0.0, 0.0) == 3 && strstr(last_log, "allowed > 0") != NULL, "h = 0: \"%s\"", last_log);
  }
  CHECK(step(a, c[0], 0.0, -0.001) == 3 && strstr(last_log, "allowed > 0") != NULL, "h < 0: \"%s\"", last_log);
  CHECK(get_real(a, c[0], "time") == 0.0, "time %g after refused steps", get_real(a, c[0], "time"));
  int differ = 0;
  double fmax = 0.0;
  for (int i = 0; i < 400; ++i) {
    for (int k = 0; k < 2; ++k) {
      set_real(a, c[k], "u_x", -0.01 + 0.01 * (i + 1) * 0.001);  // into the default block at 10 mm/s
      step(a, c[k], i * 0.001, 0.001);
    }
    differ += get_real(a, c[0], "fx") != get_real(a, c[1], "fx") || get_real(a, c[0], "fy") != get_real(a, c[1], "fy");
    fmax = fmax > fabs(get_real(a, c[1], "fx")) ? fmax : fabs(get_real(a, c[1], "fx"));
  }
  CHECK(differ == 0 && fmax > 10.0, "after zero steps %d of 400 cycles differ from a fresh instance (|fx| up to %g N)",
        differ, fmax);
  free_instance(a, c[0]);
  free_instance(a, c[1]);
  printf("FMI %d: zero and negative steps refused, nothing advanced (400 cycles identical to a fresh instance)\n",
         a->version);
}

/* A step of k cycles ramps the command from the last to the new one (first-order hold): Table 2 at
 * 650 rpm, a = 10 mm, driven at 1 ms (5 cycles of 0.2 ms) with the command at each step's end,
 * equals dexelmill run at the communication points. The tolerance, 1e-6 of the peak force, leaves
 * room for the last bits of the ramp's arithmetic (the staircase it replaces was 2.8e-2 off). */
static void multi_cycle_step(Api* a, Row* ref, int n) {
  void* c = open_table2(a, "ramp", 650.0, 0.01, "step_end", 0, 0);
  if (c == NULL) return;
  CHECK(get_real(a, c, "x") == ref[0].x, "placed at x = %.17g, the scenario's path.start %.17g", get_real(a, c, "x"),
        ref[0].x);
  const int k = 5;
  const double h = k * ref[1].t;
  double peak = 0.0, worst = 0.0;
  for (int i = k; i < n; i += k) {
    set_real(a, c, "u_x", ref[i].u_x);
    set_real(a, c, "u_y", ref[i].u_y);
    const int s = step(a, c, ref[i - k].t, h);
    if (s != 0) {
      CHECK(0, "doStep of 1 ms at t = %g: status %d: %s", ref[i - k].t, s, last_log);
      break;
    }
    const double d = hypot2(get_real(a, c, "fx") - ref[i].fx, get_real(a, c, "fy") - ref[i].fy);
    const double f = hypot2(ref[i].fx, ref[i].fy);
    worst = d > worst ? d : worst;
    peak = f > peak ? f : peak;
  }
  CHECK(peak > 100.0 && worst <= 1e-6 * peak, "1 ms steps: largest difference %g N, peak %g N", worst, peak);
  printf("FMI %d: Table 2 at 650 rpm in 1 ms steps of 5 ramped cycles: largest difference from dexelmill run %.3g N "
         "(%.2g of the peak %.1f N)\n", a->version, worst, worst / peak, peak);
  free_instance(a, c);
}

/* input_timing = "step_start": the values set before doStep(t, h) are the command at t.
 * Without derivatives the FMU ramps to them over the step (the command one step late): on a rigid
 * structure the forces are those of dexelmill run with path.start shifted back by feed * h.
 * With FMI 2's input derivatives the command is u(t) + u'(t) (t' - t): the run itself. */
static void start_timing(Api* a, const char* cli, const char* examples, const char* work, Row* ref650, int n650) {
  const double v = 0.02, h = 0.001, x0 = -0.01;  // table2.toml: path.feed, path.start
  const int k = 5;
  int n = 0;
  Row* shifted = reference(cli, examples, work, "start_timing",
                           "--set spindle.rpm=650 --set cutting.depth=0.01 --set structure.model=rigid "
                           "--set 'path.start=[-0.01002, 0.0]' --set simulation.duration=1.0", &n);
  // (the same file as rigid_file: table2.toml with structure.model = "rigid")
  CHECK(shifted != NULL && n > 1000, "reference run with path.start shifted by -feed * h");
  if (shifted == NULL) return;
  void* c = open_table2(a, "start", 650.0, 0.01, "step_start", 1, 0);
  double peak = 0.0, worst = 0.0;
  int exact = 1;
  for (int j = 0; (j + 1) * k < n; ++j) {
    const double u = x0 + v * (j * h);  // the command at the step's start
    set_real(a, c, "u_x", u);
    set_real(a, c, "u_y", 0.0);
    if (step(a, c, j * h, h) != 0) {
      CHECK(0, "doStep at %g s: %s", j * h, last_log);
      break;
    }
    exact = exact && get_real(a, c, "x") == u;  // rigid: the tool at the command, one step late
    const Row* r = &shifted[(j + 1) * k];
    const double d = hypot2(get_real(a, c, "fx") - r->fx, get_real(a, c, "fy") - r->fy), f = hypot2(r->fx, r->fy);
    worst = d > worst ? d : worst;
    peak = f > peak ? f : peak;
  }
  CHECK(exact, "step_start: the rigid tool is not at the step's start command at the step's end");
  CHECK(peak > 100.0 && worst <= 1e-6 * peak, "step_start without derivatives: largest difference %g N, peak %g N", worst,
        peak);
  printf("FMI %d: input_timing step_start, no derivatives: the command reached one step late; forces = dexelmill run "
         "with path.start - feed * h within %.2g of the peak\n", a->version, worst / peak);
  free_instance(a, c);
  free(shifted);
  if (a->version != 2) return;

  // FMI 2: with the input derivatives (canInterpolateInputs) the sdof run of Table 2 itself.
  c = open_table2(a, "derivatives", 650.0, 0.01, "step_start", 0, 0);
  const unsigned vrs[2] = {vr_of("u_x"), vr_of("u_y")};
  const int order[2] = {1, 1};
  const double du[2] = {v, 0.0};
  peak = worst = 0.0;
  for (int j = 0; (j + 1) * k < n650; ++j) {
    set_real(a, c, "u_x", x0 + v * (j * h));
    set_real(a, c, "u_y", 0.0);
    CHECK(a->set_derivatives2(c, vrs, 2, order, du) == fmi2OK, "fmi2SetRealInputDerivatives: %s", last_log);
    if (step(a, c, j * h, h) != 0) {
      CHECK(0, "doStep at %g s: %s", j * h, last_log);
      break;
    }
    const Row* r = &ref650[(j + 1) * k];
    const double d = hypot2(get_real(a, c, "fx") - r->fx, get_real(a, c, "fy") - r->fy), f = hypot2(r->fx, r->fy);
    worst = d > worst ? d : worst;
    peak = f > peak ? f : peak;
  }
  CHECK(peak > 100.0 && worst <= 1e-6 * peak, "step_start with derivatives: largest difference %g N, peak %g N", worst,
        peak);
  printf("FMI 2: input_timing step_start with input derivatives: = dexelmill run within %.2g of the peak\n", worst / peak);
  free_instance(a, c);
  // With step_end the value set is the step's end: derivatives are refused, naming the parameter.
  c = open_table2(a, "end_derivatives", 650.0, 0.01, "step_end", 0, 0);
  CHECK(a->set_derivatives2(c, vrs, 2, order, du) == fmi2Error && strstr(last_log, "input_timing") != NULL,
        "derivatives with step_end: \"%s\"", last_log);
  free_instance(a, c);
}

/* Where the tool starts: inputs not set before initialization ends come from the scenario
 * (path.start), and a start inside the material is an error at initialization, not a halt. */
static void placement(Api* a) {
  void* c = instantiate(a, "place", a->token);
  enter(a, c);
  set_string(a, c, "scenario_file", "table2.toml");
  set_real(a, c, "path.start[0]", -0.02);  // the scenario's start, not u_x's start value (-0.01)
  CHECK(exit_init(a, c) == 0, "placement from path.start: %s", last_log);
  CHECK(get_real(a, c, "x") == -0.02 && get_real(a, c, "u_x") == -0.02, "placed at x = %g, u_x = %g", get_real(a, c, "x"),
        get_real(a, c, "u_x"));
  for (int i = 0; i < 50; ++i) step(a, c, i * 2e-4, 2e-4);
  // 1e-12 m: the standing sdof oscillator's propagator rounds in the last bits (1e-16 m).
  CHECK(get_int(a, c, "flags") == 0 && fabs(get_real(a, c, "x") + 0.02) < 1e-12, "a default run: flags %d, x %.17g",
        get_int(a, c, "flags"), get_real(a, c, "x"));
  free_instance(a, c);

  c = instantiate(a, "inside", a->token);
  enter(a, c);
  set_string(a, c, "scenario_file", "table2.toml");
  set_real(a, c, "u_x", 0.05);  // 60 mm into the block, at table2.toml's depth of 10 mm
  CHECK(exit_init(a, c) == 3 && strstr(last_log, "inside the workpiece's material") != NULL,
        "placed inside the material: \"%s\"", last_log);
  free_instance(a, c);

  c = instantiate(a, "above", a->token);
  enter(a, c);
  set_string(a, c, "scenario_file", "table2.toml");
  set_real(a, c, "u_x", 0.05);
  set_real(a, c, "depth", 0.0);  // above the block: a valid start
  CHECK(exit_init(a, c) == 0, "placed above the material: %s", last_log);
  free_instance(a, c);
  printf("FMI %d: placement from the scenario's path.start; inside the material refused at initialization\n", a->version);
}

/* A spindle that turns a cycle by several tooth pitches: the FMU substeps so that no step passes a
 * tooth, and the mean torque is the power balance k_t a (2 R v) / omega of the full slot. The
 * tolerance, 1 %: the balance holds within 0.1 % up to 0.99 pitch per step, and 400 samples of
 * the torque at quasi-random phases of its tooth-period ripple (about 3 %) leave less than 0.5 %.
 * With one substep allowed the step is a warning naming the speed. */
static void fast_spindle(Api* a) {
  const double rpm = 97000.0, v = 0.02, dt = 2e-4;  // a cycle turns 116.4 deg, 3.2 pitches of 36 deg
  void* c = open_table2(a, "fast", rpm, 0.01, "step_end", 1, 0);
  if (c == NULL) return;
  double sum = 0.0;
  int samples = 0, status = 0;
  for (int j = 1; j <= 3000; ++j) {
    set_real(a, c, "u_x", -0.01 + v * j * dt);
    status |= step(a, c, (j - 1) * dt, dt);
    if (j * dt > 0.52) {  // full slot from 0.5 s
      sum += get_real(a, c, "torque");
      ++samples;
    }
  }
  const double omega = rpm * 2.0 * M_PI / 60.0, expected = 1e8 * 0.01 * (2 * 0.01 * v) / omega;
  const double ratio = sum / samples / expected;
  CHECK(status == 0 && (get_int(a, c, "flags") & 12) == 0, "97000 rpm: status %d, flags %d: %s", status,
        get_int(a, c, "flags"), last_log);
  CHECK(fabs(ratio - 1.0) < 0.01, "97000 rpm: mean torque %g N m, power balance %g N m (ratio %.4f)", sum / samples,
        expected, ratio);
  free_instance(a, c);
  c = open_table2(a, "fast1", rpm, 0.01, "step_end", 1, 1);
  set_real(a, c, "u_x", -0.01 + v * dt);
  CHECK(step(a, c, 0.0, dt) == 1 && strstr(last_log, "spindle_rpm = 97000") != NULL &&
            strstr(last_log, "not reliable") != NULL && (get_int(a, c, "flags") & 12) != 0,
        "97000 rpm with one substep: \"%s\", flags %d", last_log, get_int(a, c, "flags"));
  free_instance(a, c);
  printf("FMI %d: 97000 rpm (3.2 pitches per cycle): substepped, mean torque %.4f of the power balance; with "
         "max_substeps = 1 a warning naming the speed\n", a->version, ratio);
}

/* sources/ as an importer's generic build takes it: every .cpp with `-I sources` (and the C++20 the
 * FMU declares), two at a time, linked into a binary that gives Table 2's forces. */
static int generic_build(const char* work) {
  char cmd[4096];
  snprintf(cmd, sizeof cmd,
           "rm -rf %s/generic && mkdir -p %s/generic && cd %s/fmu/sources && find . -name '*.cpp' | sed 's|^\\./||' | "
           "xargs -P 2 -I{} sh -c 'c++ -std=c++20 -O2 -fPIC -I. -c \"{}\" -o \"%s/generic/$(echo {} | tr / _).o\"' && "
           "c++ -shared %s/generic/*.o -o %s/generic.so",
           work, work, work, work, work, work);
  return run(cmd);
}

int main(int argc, char** argv) {
  if (argc < 6) {
    fprintf(stderr, "usage: fmu_importer FMU 2|3 DEXELMILL_CLI EXAMPLES_DIR WORK_DIR [--sources] [--rebuild] [--generic]\n");
    return 2;
  }
  const char *fmu = argv[1], *cli = argv[3], *examples = argv[4], *work = argv[5];
  Api a;
  memset(&a, 0, sizeof a);
  a.version = atoi(argv[2]);
  int rebuild = 0, generic = 0, sources = 0;
  for (int i = 6; i < argc; ++i) {
    rebuild = rebuild || strcmp(argv[i], "--rebuild") == 0;
    generic = generic || strcmp(argv[i], "--generic") == 0;
    sources = sources || strcmp(argv[i], "--sources") == 0;
  }
  sources = sources || rebuild || generic;
  const char* platform = a.version == 2 ? "linux64" : "x86_64-linux";
  char cmd[8192], path[2048];

  snprintf(cmd, sizeof cmd, "rm -rf %s && mkdir -p %s && unzip -q %s -d %s/fmu", work, work, fmu, work);
  if (run(cmd) != 0) return 1;
  const char* layout[] = {"modelDescription.xml", "sources/build.sh", "resources/default.toml", "resources/table2.toml",
                          "documentation/index.html"};
  for (size_t i = 0; i < sizeof layout / sizeof layout[0]; ++i) {
    snprintf(path, sizeof path, "%s/fmu/%s", work, layout[i]);
    FILE* f = fopen(path, "r");
    CHECK(f != NULL, "the FMU lacks %s", layout[i]);
    if (f != NULL) fclose(f);
  }
  snprintf(path, sizeof path, "%s/fmu/modelDescription.xml", work);
  char* xml = read_file(path);
  if (xml == NULL) return 1;
  CHECK(strstr(xml, a.version == 2 ? "fmiVersion=\"2.0\"" : "fmiVersion=\"3.0\"") != NULL, "fmiVersion");
  attribute(strstr(xml, "<fmiModelDescription"), a.version == 2 ? "guid" : "instantiationToken", a.token, sizeof a.token);
  read_variables(xml, a.version);

  // The parameters are exactly the key table's, plus scenario_file, z_input and input_timing.
  snprintf(path, sizeof path, "%s/keys.json", work);
  snprintf(cmd, sizeof cmd, "%s keys --format json > %s", cli, path);
  if (run(cmd) != 0) return 1;
  static char expected[MAX_VARS][128];
  int ne = expected_parameters(path, expected, MAX_VARS - 2);
  snprintf(expected[ne++], 128, "scenario_file");
  snprintf(expected[ne++], 128, "z_input");
  snprintf(expected[ne++], 128, "input_timing");
  int nparams = 0;
  for (int i = 0; i < nvars; ++i) {
    if (strcmp(vars[i].causality, "parameter") != 0) continue;
    ++nparams;
    int found = 0;
    for (int j = 0; j < ne; ++j) found = found || strcmp(expected[j], vars[i].name) == 0;
    CHECK(found, "parameter %s is not a key of the key table", vars[i].name);
  }
  for (int j = 0; j < ne; ++j) {
    int found = 0;
    for (int i = 0; i < nvars; ++i) found = found || (strcmp(vars[i].name, expected[j]) == 0 && strcmp(vars[i].causality, "parameter") == 0);
    CHECK(found, "key %s is not a parameter of modelDescription.xml", expected[j]);
  }
  CHECK(nparams == ne && ne > 50, "%d parameters in modelDescription.xml, %d from the key table", nparams, ne);
  printf("FMI %d: modelDescription.xml: %d variables, %d parameters = the key table's\n", a.version, nvars, nparams);

  snprintf(a.resources, sizeof a.resources, "%s/fmu/resources/", work);
  snprintf(path, sizeof path, "%s/fmu/binaries/%s/dexelmill.so", work, platform);
  if (!load(&a, path)) return 1;

  int n10 = 0, n30 = 0;
  Row* ref10 = reference(cli, examples, work, "run10", "--set spindle.rpm=600 --set cutting.depth=0.01", &n10);
  Row* ref30 = reference(cli, examples, work, "run30", "--set spindle.rpm=600 --set cutting.depth=0.03", &n30);
  CHECK(ref10 != NULL && ref30 != NULL && n10 > 1000 && n30 > 1000, "reference runs");
  if (ref10 == NULL || ref30 == NULL) return 1;
  table2(&a, examples, ref10, n10, ref30, n30, 1, 0.0);
  parameter_acts_as_set(&a, cli, examples, work);
  bad_input(&a);
  independent_variable(&a);
  zero_step(&a);
  snprintf(rigid_file, sizeof rigid_file, "%s/table2_rigid.toml", work);
  snprintf(cmd, sizeof cmd, "sed 's/^model = \"sdof-x\"/model = \"rigid\"/' %s/table2.toml > %s && grep -q rigid %s",
           examples, rigid_file, rigid_file);
  CHECK(run(cmd) == 0, "writing %s", rigid_file);
  int n650 = 0;
  Row* ref650 = reference(cli, examples, work, "run650", "--set spindle.rpm=650 --set cutting.depth=0.01", &n650);
  CHECK(ref650 != NULL && n650 > 1000, "reference run at 650 rpm");
  if (ref650 != NULL) {
    multi_cycle_step(&a, ref650, n650);
    start_timing(&a, cli, examples, work, ref650, n650);
    free(ref650);
  }
  placement(&a);
  fast_spindle(&a);

  if (sources) {
    // Only the sources inside the FMU: no header from the system's fmt, toml++, Eigen or dexelmill.
    snprintf(cmd, sizeof cmd,
             "cd %s/fmu/sources && for f in $(sed -n 's/^  \\(src.*\\) \\\\$/\\1/p' build.sh); do "
             "c++ -std=c++20 -I. -M $f; done "
             "| grep -E '/usr/include/(eigen3|toml\\+\\+|fmt|dexelmill)/|/usr/local/include' && exit 1 || exit 0",
             work);
    CHECK(run(cmd) == 0, "sources/ needs headers from outside the FMU (listed above)");
  }
  for (int pass = 0; pass < 2; ++pass) {
    if (!(pass == 0 ? rebuild : generic)) continue;
    if (pass == 0) {
      snprintf(cmd, sizeof cmd, "sh %s/fmu/sources/build.sh %s/rebuilt.so", work, work);
      CHECK(run(cmd) == 0, "sources/build.sh failed");
    } else {
      CHECK(generic_build(work) == 0, "the generic build (every .cpp in sources/ with -I sources) failed");
    }
    Api b = a;
    snprintf(path, sizeof path, "%s/%s.so", work, pass == 0 ? "rebuilt" : "generic");
    if (load(&b, path)) {
      // The generic build compiles with the importer's flags (-O2, errno kept) rather than the
      // project's (-O3, -fno-math-errno): g++ then contracts other multiply-adds into FMAs, which
      // round differently in the last bit; the chattering cut amplifies such differences over
      // its vibration's growth. The forces must agree to 1e-6 of the peak (what the FMU's own
      // step-size tests allow), bit for bit for the project's own rebuild.
      table2(&b, examples, ref10, n10 / 4, ref30, n30 / 4, 0, pass == 0 ? 0.0 : 1e-6);
      printf("FMI %d: the binary %s gives the forces of dexelmill run%s\n", a.version,
             pass == 0 ? "rebuilt by sources/build.sh" : "of the generic build (every .cpp, -I sources)",
             pass == 0 ? " bit for bit" : " within 1e-6 of the peak");
    }
  }
  free(ref10);
  free(ref30);
  free(xml);
  printf(failures == 0 ? "all FMU checks passed\n" : "%d FMU checks failed\n", failures);
  return failures == 0 ? 0 : 1;
}
