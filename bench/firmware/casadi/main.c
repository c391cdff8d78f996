/* Measurement image of Pinocchio's CasADi-generated C (bench/pinocchio/gen_casadi.cpp) on the
 * Cortex-M4F (casadi_real = float) and the Cortex-M7 (double): each function called once
 * between the markers dynsimp_measure_begin(id) / dynsimp_measure_end(id) at the first state,
 * then at the others, with the same output protocol as the Rust image (bench/firmware/image):
 * "case ID FUNCTION INPUT" and "out FUNCTION K WORDS...", numbers as the hex of their bits.
 * states.h holds the KR500 states the Rust image printed (bit for bit). */
#include <stdint.h>
#include <string.h>

#include "pin_casadi.h"
#include "states.h"

typedef casadi_real real;
enum { N = 6 };

/* ---- output through semihosting ---------------------------------------------------------- */
static void semihosting(uint32_t op, uint32_t arg) {
  register uint32_t r0 __asm__("r0") = op;
  register uint32_t r1 __asm__("r1") = arg;
  __asm__ volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
}

static char line[4096];
static unsigned len;

static void put(const char *s) {
  while (*s && len + 2 < sizeof line) line[len++] = *s++;
}
static void put_number(unsigned n) {
  char d[12];
  int k = 0;
  do { d[k++] = (char)('0' + n % 10); n /= 10; } while (n);
  put(" ");
  while (k) { char c[2] = {d[--k], 0}; put(c); }
}
static void put_real(real x) {
  static const char hex[] = "0123456789abcdef";
  char s[20];
  int digits = (int)(2 * sizeof(real)), k = 0;
  uint64_t bits = 0;
  memcpy(&bits, &x, sizeof x);
  s[k++] = ' ';
  s[k++] = sizeof(real) == 4 ? 'f' : 'd';
  s[k++] = ':';
  for (int i = digits - 1; i >= 0; --i) s[k++] = hex[(bits >> (4 * i)) & 0xf];
  s[k] = 0;
  put(s);
}
static void end_line(void) {
  line[len++] = '\n';
  line[len] = 0;
  semihosting(0x04, (uint32_t)(uintptr_t)line);
  len = 0;
}
void fault(void) {
  put("fault");
  end_line();
  semihosting(0x18, 0x20023);
  for (;;) {}
}

/* ---- markers ------------------------------------------------------------------------------- */
volatile uint32_t measure_begun, measure_ended;
__attribute__((noinline)) void dynsimp_measure_begin(uint32_t id) { measure_begun = id; }
__attribute__((noinline)) void dynsimp_measure_end(uint32_t id) { measure_ended = id; }

/* ---- the functions, each behind one call ----------------------------------------------------- */
struct state { real q[N], qd[N], qdd[N], tau[N]; };

static casadi_int iw[64];
static real w[4096];

/* CasADi's work vectors must fit the static ones above (checked once, before measuring). */
static int fits(int (*work)(casadi_int *, casadi_int *, casadi_int *, casadi_int *)) {
  casadi_int a, r, i, ww;
  return work(&a, &r, &i, &ww) == 0 && a <= 3 && r <= 2 && i <= 64 && ww <= 4096;
}

__attribute__((noinline)) void c_rnea(const struct state *s, real *out) {
  const real *arg[3] = {s->q, s->qd, s->qdd};
  real *res[1] = {out};
  pin_rnea(arg, res, iw, w, 0);
}
__attribute__((noinline)) void c_crba(const struct state *s, real *out) {
  const real *arg[1] = {s->q};
  real *res[1] = {out};
  pin_crba(arg, res, iw, w, 0);
}
__attribute__((noinline)) void c_crba_nle(const struct state *s, real *out) {
  const real *arg[2] = {s->q, s->qd};
  real *res[2] = {out, out + N * N};
  pin_crba_nle(arg, res, iw, w, 0);
}
__attribute__((noinline)) void c_aba(const struct state *s, real *out) {
  const real *arg[3] = {s->q, s->qd, s->tau};
  real *res[1] = {out};
  pin_aba(arg, res, iw, w, 0);
}
__attribute__((noinline)) void c_gravity(const struct state *s, real *out) {
  const real *arg[1] = {s->q};
  real *res[1] = {out};
  pin_gravity(arg, res, iw, w, 0);
}

struct function {
  const char *name;
  void (*call)(const struct state *, real *);
  int outputs;
  int (*work)(casadi_int *, casadi_int *, casadi_int *, casadi_int *);
};

static const struct function functions[] = {
    {"casadi::rnea", c_rnea, N, pin_rnea_work},
    {"casadi::crba", c_crba, N * N, pin_crba_work},
    {"casadi::crba_nle", c_crba_nle, N * N + N, pin_crba_nle_work},
    {"casadi::aba", c_aba, N, pin_aba_work},
    {"casadi::gravity", c_gravity, N, pin_gravity_work},
};

static struct state states[KR500_STATES];

static double from_bits(uint64_t bits) {
  double x;
  memcpy(&x, &bits, sizeof x);
  return x;
}

int main(void) {
  for (int k = 0; k < KR500_STATES; ++k)
    for (int j = 0; j < N; ++j) {
      states[k].q[j] = (real)from_bits(KR500_STATE_BITS[k][0][j]);
      states[k].qd[j] = (real)from_bits(KR500_STATE_BITS[k][1][j]);
      states[k].qdd[j] = (real)from_bits(KR500_STATE_BITS[k][2][j]);
      states[k].tau[j] = (real)from_bits(KR500_STATE_BITS[k][3][j]);
    }
  put(sizeof(real) == 4 ? "image casadi-float" : "image casadi-double");
  end_line();
  uint32_t id = 0;
  put("case");
  put_number(id);
  put(" overhead none");
  end_line();
  dynsimp_measure_begin(id);
  dynsimp_measure_end(id);
  ++id;
  static real out[N * N + N];
  for (unsigned f = 0; f < sizeof functions / sizeof functions[0]; ++f) {
    if (!fits(functions[f].work)) {
      put("error work vectors too small for ");
      put(functions[f].name);
      end_line();
      semihosting(0x18, 0x20023);
    }
    for (int k = 0; k < KR500_STATES; ++k) {
      if (k == 0) {
        put("case");
        put_number(id);
        put(" ");
        put(functions[f].name);
        put(" box");
        end_line();
        dynsimp_measure_begin(id);
        functions[f].call(&states[k], out);
        dynsimp_measure_end(id);
        ++id;
      } else {
        functions[f].call(&states[k], out);
      }
      put("out ");
      put(functions[f].name);
      put_number((unsigned)k);
      for (int i = 0; i < functions[f].outputs; ++i) put_real(out[i]);
      end_line();
    }
  }
  put("done");
  put_number(id);
  end_line();
  semihosting(0x18, 0x20026);
  return 0;
}
