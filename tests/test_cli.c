/* The softdisk command: error paths of each command with their exit codes
 * and messages, and an init -> eval round trip. The binary comes from
 * SOFTDISK_BIN. */
#include "testlib.h"

#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

static char out_path[512], err_path[512], dir_path[256];
static char *out_text, *err_text;

static int setup(void **state)
{
    (void)state;
    snprintf(dir_path, sizeof dir_path, "%s", sd_test_tmpdir());
    snprintf(out_path, sizeof out_path, "%s/stdout", dir_path);
    snprintf(err_path, sizeof err_path, "%s/stderr", dir_path);
    return 0;
}

static int teardown(void **state)
{
    (void)state;
    free(out_text);
    free(err_text);
    out_text = err_text = NULL;
    sd_test_rmdir(dir_path);
    return 0;
}

/* The shell command that runs "softdisk ARGS" in dir_path, stdout and
 * stderr to out_path and err_path. */
static void command(const char *args, char *cmd, size_t len)
{
    const char *bin = getenv("SOFTDISK_BIN");
    if (bin == NULL)
        bin = "build/softdisk";
    snprintf(cmd, len, "cd %s && %s%s %s >%s 2>%s", dir_path,
             bin[0] == '/' ? "" : "\"$OLDPWD\"/", bin, args, out_path,
             err_path);
}

/* After a command: stdout and stderr into out_text and err_text, and the
 * exit status from the status of system(). */
static int finish(int st)
{
    free(out_text);
    free(err_text);
    out_text = sd_test_slurp(out_path, NULL);
    err_text = sd_test_slurp(err_path, NULL);
    assert_non_null(out_text);
    assert_non_null(err_text);
    assert_true(WIFEXITED(st));
    return WEXITSTATUS(st);
}

/* Run "softdisk ARGS" and return its exit status; stdout and stderr are in
 * out_text and err_text. */
static int run(const char *args)
{
    char cmd[4096];
    command(args, cmd, sizeof cmd);
    return finish(system(cmd));
}

/* As run(), in a child process of its own, and *peak_kb is the largest
 * resident set of the command (getrusage of the child's own children, the
 * shell and softdisk, so no earlier command counts). */
static int run_peak(const char *args, long *peak_kb)
{
    char cmd[4096];
    int fd[2], st = -1;
    long kb = -1;
    pid_t pid;
    command(args, cmd, sizeof cmd);
    assert_int_equal(pipe(fd), 0);
    pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        struct rusage ru;
        int cst = system(cmd);
        long max = getrusage(RUSAGE_CHILDREN, &ru) == 0 ? ru.ru_maxrss : -1;
        ssize_t w = write(fd[1], &max, sizeof max);
        _exit(w == (ssize_t)sizeof max && WIFEXITED(cst) ? WEXITSTATUS(cst)
                                                         : 255);
    }
    close(fd[1]);
    assert_int_equal(read(fd[0], &kb, sizeof kb), (ssize_t)sizeof kb);
    close(fd[0]);
    assert_int_equal(waitpid(pid, &st, 0), pid);
    *peak_kb = kb;
    return finish(st);
}

/* Whether NAME exists in the test's folder. */
/* 1 if the files NAME_A and NAME_B of the test folder have the same
 * bytes. */
static int same_bytes(const char *name_a, const char *name_b)
{
    char a[512], b[512];
    FILE *fa, *fb;
    int ca, cb, same = 1;
    snprintf(a, sizeof a, "%s/%s", dir_path, name_a);
    snprintf(b, sizeof b, "%s/%s", dir_path, name_b);
    fa = fopen(a, "rb");
    fb = fopen(b, "rb");
    if (fa == NULL || fb == NULL)
        same = 0;
    /* Both files are read to their ends: one that ends first differs. */
    while (same) {
        ca = getc(fa);
        cb = getc(fb);
        same = ca == cb;
        if (ca == EOF || cb == EOF)
            break;
    }
    if (fa != NULL)
        fclose(fa);
    if (fb != NULL)
        fclose(fb);
    return same;
}

static int exists(const char *name)
{
    char path[800];
    snprintf(path, sizeof path, "%s/%s", dir_path, name);
    return access(path, F_OK) == 0;
}

/* The number of lines of a text (newline characters; a last line without
 * one counts too). */
static size_t lines_of(const char *text)
{
    size_t n = 0;
    const char *c;
    for (c = text; *c != '\0'; c++)
        n += *c == '\n';
    return n + (c > text && c[-1] != '\n');
}

struct cli_case {
    const char *args;
    int status;
    const char *message; /* expected part of stderr */
};

static const struct cli_case usage_cases[] = {
    {"", 2, "usage: softdisk COMMAND"},
    {"frobnicate", 2, "unknown command 'frobnicate'"},
    {"init --bogus 3", 2, "unknown option '--bogus'"},
    {"init --n 7 --phi 0.9 --potential harmonic --seed 1 -o p.xyz", 2,
     "--n: N = 7 must be even"},
    {"init --n 0 --phi 0.9 --potential harmonic --seed 1 -o p.xyz", 2,
     "--n: N = 0 must be even and positive"},
    {"init --n 12x --phi 0.9 --potential harmonic --seed 1 -o p.xyz", 2,
     "--n: '12x' is not a whole number"},
    {"init --n 64 --phi 1.5 --potential harmonic --seed 1 -o p.xyz", 2,
     "--phi: 1.5 is outside (0, 1)"},
    {"init --n 64 --phi 0 --potential harmonic --seed 1 -o p.xyz", 2,
     "--phi: 0 is outside (0, 1)"},
    {"init --n 64 --phi abc --potential harmonic --seed 1 -o p.xyz", 2,
     "--phi: 'abc' is not a finite number"},
    {"init --n 64 --phi nan --potential harmonic --seed 1 -o p.xyz", 2,
     "--phi: 'nan' is not a finite number"},
    {"init --n 64 --phi 0.9 --potential lj --seed 1 -o p.xyz", 2,
     "--potential: potential 'lj' is not one of"},
    {"init --n 64 --phi 0.9 --potential harmonic --seed -1 -o p.xyz", 2,
     "--seed: '-1' is not a whole number"},
    {"init --n 64 --phi 0.9 --potential harmonic --seed 1", 2,
     "missing -o FILE.xyz"},
    {"init --phi 0.9 --potential harmonic --seed 1 -o p.xyz", 2,
     "missing --n N"},
    {"init --n 64 --phi 0.9 --potential harmonic --seed 1 --ftol -1 -o p.xyz",
     2, "--ftol: -1 must be > 0"},
    {"init --n", 2, "--n needs a value"},
    {"eval", 2, "missing FILE.xyz"},
    {"eval a.xyz b.xyz", 2, "one state file only"},
    {"eval a.xyz --bogus", 2, "unknown option '--bogus'"},
    {"eval a.xyz --potential lj", 2, "--potential: potential 'lj'"},
    {"eval a.xyz --offset x", 2, "--offset: 'x' is not a finite number"},
    {"modulus", 2, "modulus: missing FILE.xyz"},
    {"modulus a.xyz b.xyz", 2, "one state file only"},
    {"modulus a.xyz --bogus 1", 2, "unknown option '--bogus'"},
    {"modulus a.xyz --dgamma", 2, "--dgamma needs a value"},
    {"modulus a.xyz --dgamma x", 2, "--dgamma: 'x' is not a finite number"},
    {"modulus a.xyz --dgamma 0", 2, "--dgamma: 0 must be in (0, 0.1]"},
    {"modulus a.xyz --dgamma 0.5", 2, "--dgamma: 0.5 must be in (0, 0.1]"},
    {"modulus a.xyz --ftol -1e-13", 2, "--ftol: -1e-13 must be positive"},
    {"flowcurve", 2, "flowcurve: missing SCENE.ini"},
    {"flowcurve --jobs 0", 2, "--jobs: '0' must be at least 1"},
    {"flowcurve --bogus", 2, "unknown option '--bogus'"},
};

/* Each usage error: exit status 2 and exactly one line on stderr, which
 * names the cause; nothing on stdout and no output file. The bare command
 * (the first case) prints the whole usage text instead. */
static void test_cli_usage_errors_exit_2_with_one_line(void **state)
{
    size_t k;
    (void)state;
    for (k = 0; k < sizeof usage_cases / sizeof usage_cases[0]; k++) {
        int st = run(usage_cases[k].args);
        const size_t lines = lines_of(err_text);
        if (st != usage_cases[k].status ||
            strstr(err_text, usage_cases[k].message) == NULL ||
            (k > 0 && lines != 1) || (k == 0 && lines < 2)) {
            print_error("softdisk %s: status %d, %zu lines on stderr '%s'; "
                        "expected %d with '%s' on one line\n",
                        usage_cases[k].args, st, lines, err_text,
                        usage_cases[k].status, usage_cases[k].message);
            fail();
        }
        /* No output on failure: none on stdout, no state file. */
        assert_string_equal(out_text, "");
        assert_false(exists("p.xyz"));
    }
}

static void write_file(const char *name, const char *text)
{
    char path[512];
    snprintf(path, sizeof path, "%s/%s", dir_path, name);
    sd_test_write_file(path, text);
}

#define HDR                                                                    \
    "Lattice=\"10 0 0 0 10 0 0 0 1\" "                                         \
    "Properties=species:S:1:pos:R:3:radius:R:1 potential=harmonic\n"

static void test_cli_bad_files_exit_1_naming_file_and_line(void **state)
{
    (void)state;
    assert_int_equal(run("eval missing.xyz"), 1);
    assert_non_null(strstr(err_text, "cannot open missing.xyz"));
    write_file("neg.xyz", "2\n" HDR "S 1 1 0 1\nS 4 4 0 -1\n");
    assert_int_equal(run("eval neg.xyz"), 1);
    assert_non_null(strstr(err_text, "neg.xyz:4: disk 1: radius -1"));
    write_file("nan.xyz", "2\n" HDR "S 1 1 0 1\nS nan 4 0 1\n");
    assert_int_equal(run("eval nan.xyz"), 1);
    assert_non_null(strstr(err_text, "nan.xyz:4: disk 1: position"));
    write_file("short.xyz", "3\n" HDR "S 1 1 0 1\nS 4 4 0 1\n");
    assert_int_equal(run("eval short.xyz"), 1);
    assert_non_null(strstr(err_text, "short.xyz:5: file ended after 2 of 3"));
    write_file("small.xyz", "2\nLattice=\"5 0 0 0 5 0 0 0 1\" "
                            "Properties=species:S:1:pos:R:3:radius:R:1 "
                            "potential=harmonic\nL 1 1 0 1.4\nL 3 3 0 1.4\n");
    assert_int_equal(run("eval small.xyz"), 1);
    assert_non_null(strstr(err_text, "smaller than 2 (d_max + skin)"));
    write_file("same.xyz", "2\n" HDR "S 1 1 0 1\nS 1 1 0 1\n");
    assert_int_equal(run("eval same.xyz"), 1);
    assert_non_null(strstr(err_text, "disks 0 and 1 coincide"));
    /* Offset outside [0, L) on a good file is a usage error. */
    write_file("ok.xyz", "2\n" HDR "S 1 1 0 1\nS 2.5 1 0 1\n");
    assert_int_equal(run("eval ok.xyz --offset 10"), 2);
    assert_non_null(strstr(err_text, "--offset: offset 10 outside [0, L)"));
    /* FIRE not converging: exit 1 and no output file. */
    assert_int_equal(run("init --n 64 --phi 0.9 --potential harmonic --seed 1"
                         " --max-iter 3 -o p.xyz"),
                     1);
    assert_non_null(strstr(err_text, "FIRE did not reach"));
    assert_false(exists("p.xyz"));
    assert_int_equal(run("eval p.xyz"), 1);
    assert_non_null(strstr(err_text, "cannot open p.xyz"));
    /* A folder that does not exist: exit 1, named. */
    assert_int_equal(run("init --n 64 --phi 0.9 --potential harmonic --seed 1"
                         " -o nowhere/p.xyz"),
                     1);
    assert_non_null(strstr(err_text, "nowhere/p.xyz"));
}

static double value_of(const char *text, const char *name)
{
    char key[64];
    const char *p;
    snprintf(key, sizeof key, "\n%s ", name);
    p = strstr(text, key);
    if (p == NULL && strncmp(text, key + 1, strlen(key + 1)) == 0)
        p = text - 1;
    assert_non_null(p);
    return strtod(p + strlen(key), NULL);
}

static void test_cli_init_then_eval_round_trip(void **state)
{
    static const char *init_lines[] = {"p0",         "energy_per_disk",
                                       "z",          "z_no_rattlers",
                                       "iterations", "max_force"};
    static const char *eval_lines[] = {
        "energy", "pxx", "pyy", "pxy", "pressure", "shear_stress", "contacts"};
    char *init_out, *eval_out;
    char path[512];
    size_t k, lines = 0;
    char *csv, *c;
    (void)state;
    assert_int_equal(run("init --n 128 --phi 0.9137 --potential hertzian "
                         "--seed 5 -o p.xyz"),
                     0);
    for (k = 0; k < 6; k++)
        (void)value_of(out_text, init_lines[k]);
    assert_true(value_of(out_text, "max_force") < 1e-13);
    init_out = strdup(out_text);
    assert_int_equal(run("eval p.xyz --forces f.csv"), 0);
    for (k = 0; k < 7; k++)
        (void)value_of(out_text, eval_lines[k]);
    /* eval of the packing measures what init reported. */
    sd_assert_bits_equal(value_of(out_text, "pressure"),
                         value_of(init_out, "p0"));
    sd_assert_close(value_of(out_text, "energy") / 128.0,
                    value_of(init_out, "energy_per_disk"), 1e-15, 0);
    sd_assert_bits_equal(value_of(out_text, "shear_stress"),
                         -value_of(out_text, "pxy"));
    snprintf(path, sizeof path, "%s/f.csv", dir_path);
    csv = sd_test_slurp(path, NULL);
    assert_non_null(csv);
    assert_non_null(strstr(csv, "\ni,fx,fy\n0,"));
    for (c = csv; *c; c++)
        lines += *c == '\n';
    assert_int_equal(lines, 128 + 2);
    free(csv);
    /* modulus of the same packing: the reference needs no relaxation, so
     * its pressure and sigma are eval's, bit for bit. */
    eval_out = strdup(out_text);
    assert_int_equal(run("modulus p.xyz"), 0);
    sd_assert_bits_equal(value_of(out_text, "pressure"),
                         value_of(init_out, "p0"));
    sd_assert_bits_equal(value_of(out_text, "sigma0"),
                         value_of(eval_out, "shear_stress"));
    assert_true(value_of(out_text, "iterations_reference") == 0.0);
    assert_true(value_of(out_text, "G0") > 0.0);
    assert_true(value_of(out_text, "G0") < value_of(out_text, "G_affine"));
    sd_assert_close(value_of(out_text, "V_s"),
                    sqrt(value_of(out_text, "G0") / value_of(out_text, "rho")),
                    1e-15, 0.0);
    assert_non_null(strstr(out_text, "\nlinear yes\n"));
    free(eval_out);
    free(init_out);
    assert_int_equal(run("modulus --help"), 0);
    assert_non_null(strstr(out_text, "usage: softdisk modulus"));
    assert_int_equal(run("modulus missing.xyz"), 1);
    assert_non_null(strstr(err_text, "missing.xyz"));
    /* Each command describes itself. */
    assert_int_equal(run("init --help"), 0);
    assert_non_null(strstr(out_text, "usage: softdisk init"));
    assert_int_equal(run("eval --help"), 0);
    assert_non_null(strstr(out_text, "usage: softdisk eval"));
    assert_int_equal(run("--help"), 0);
    assert_non_null(strstr(out_text, "commands:"));
}

static void test_cli_run_errors_and_folder_rules(void **state)
{
    (void)state;
    assert_int_equal(run("run missing.ini"), 1);
    assert_non_null(strstr(err_text, "cannot open missing.ini"));
    assert_int_equal(run("run"), 2);
    assert_non_null(strstr(err_text, "missing SCENE.ini"));
    write_file("s.ini", "scene = ss\ngdott = 1\n");
    assert_int_equal(run("run s.ini"), 2);
    assert_non_null(strstr(err_text, "s.ini:2: unknown key 'gdott'"));
    write_file("s.ini", "scene = ss\nn = 64\nsteps = 20\nout = o\n");
    assert_int_equal(run("run s.ini phi=1.5"), 2);
    assert_non_null(strstr(err_text, "phi = 1.5 is outside the allowed "
                                     "range (0, 1)"));
    assert_int_equal(run("run s.ini out="), 2);
    assert_non_null(strstr(err_text, "out must not be empty"));
    write_file("t.ini", "scene = ss\nn = 64\nsteps = 20\n");
    assert_int_equal(run("run t.ini"), 2);
    assert_non_null(strstr(err_text, "t.ini: missing required key 'out'"));
    assert_int_equal(run("run s.ini --quiet"), 0);
    assert_non_null(strstr(out_text, "sigma[eps/r0^2] "));
    assert_non_null(strstr(out_text, "pressure[eps/r0^2] "));
    /* Every printed error says what it is: 2 samples' worth of blocks
     * reach no plateau, so each is a lower bound. */
    {
        const char *line = out_text;
        size_t errors = 0;
        while (line != NULL && *line != '\0') {
            const char *end = strchr(line, '\n');
            const size_t n = end ? (size_t)(end - line) : strlen(line);
            char buf[512];
            snprintf(buf, sizeof buf, "%.*s", (int)n, line);
            if (strstr(buf, " +- ") != NULL) {
                if (strstr(buf, " (lower bound: no blocking plateau, run "
                                "longer)") == NULL)
                    fail_msg("an error without its caveat: '%s'", buf);
                errors++;
            }
            line = end ? end + 1 : NULL;
        }
        assert_true(errors >= 2);
    }
    assert_non_null(strstr(out_text, "\nerrors: 1 sigma of the time average "
                                     "of this one trajectory"));
    assert_int_equal(run("run s.ini --quiet"), 2);
    assert_non_null(strstr(err_text, "exists: use --force"));
    assert_int_equal(run("run s.ini --quiet --force"), 0);
    assert_int_equal(run("run --resume o --quiet"), 0);
    /* --force may start from a state in the folder it replaces; with init
     * the file gives N (n in the scene is refused). */
    assert_int_equal(run("run s.ini init=o/final.xyz --force --quiet"), 2);
    assert_non_null(strstr(err_text, "s.ini:2: n is for a fresh packing"));
    write_file("i.ini", "scene = ss\nsteps = 20\nout = o\n");
    assert_int_equal(run("run i.ini init=o/final.xyz --force --quiet"), 0);
    /* Dilute and huge boxes: memory stays O(N). A cell grid over the box
     * would need (L / cell)^2 cells, 1e40 for the dilute box of side 4e20
     * and 1e59 for the box of side 1e30; each command must instead peak
     * below twice the resident memory of an init of 64 disks at phi = 0.9
     * (3.6 MB measured; the dilute init and the huge eval 3.4 and 3.3 MB). */
    {
        long ref_kb, kb;
        assert_int_equal(run_peak("init --n 64 --phi 0.9 --potential "
                                  "harmonic --seed 1 --quiet -o ref.xyz",
                                  &ref_kb),
                         0);
        assert_int_equal(run_peak("init --n 4 --phi 1e-40 --potential "
                                  "harmonic --seed 1 --quiet -o dilute.xyz",
                                  &kb),
                         0);
        print_message("peak memory: init of 64 disks %ld kB, dilute init "
                      "%ld kB",
                      ref_kb, kb);
        assert_true(ref_kb > 0 && kb < 2 * ref_kb);
        write_file("huge.xyz", "2\nLattice=\"1e30 0 0 0 1e30 0 0 0 1\" "
                               "Properties=species:S:1:pos:R:3:radius:R:1 "
                               "potential=harmonic\nSm 1 1 0 1\nSm 5 5 0 1\n");
        assert_int_equal(run_peak("eval huge.xyz", &kb), 0);
        print_message(", eval of the huge box %ld kB\n", kb);
        assert_true(kb < 2 * ref_kb);
    }
    assert_int_equal(run("run --resume nowhere --quiet"), 1);
    assert_non_null(strstr(err_text, "nowhere/params.ini"));
    assert_int_equal(run("run s.ini dt=5 out=u --quiet"), 1);
    assert_non_null(strstr(err_text, "above the stability limit"));
    assert_int_equal(run("run --help"), 0);
    assert_non_null(strstr(out_text, "usage: softdisk run"));
    assert_int_equal(run("demo --print"), 0);
    assert_non_null(strstr(out_text, "scene=ss"));
    assert_int_equal(run("demo --help"), 0);
    assert_non_null(strstr(out_text, "usage: softdisk demo"));
    assert_null(strstr(out_text, "scene=ss"));
    assert_int_equal(run("--version"), 0);
    assert_non_null(strstr(out_text, "softdisk "));
    assert_non_null(strstr(out_text, "checkpoint format 2"));
    /* --key=value wherever --key value is accepted. */
    assert_int_equal(run("init --n=64 --phi=0.9 --potential=harmonic "
                         "--seed=2 --quiet -o kv.xyz"),
                     0);
    assert_int_equal(run("eval kv.xyz --offset=0.5"), 0);
    assert_int_equal(run("modulus kv.xyz --dgamma=0"), 2);
    assert_non_null(strstr(err_text, "--dgamma: 0 must be in (0, 0.1]"));
    /* key=value as well, for every command that takes flags: the same
     * packing (byte for byte), the same refusal. out=FILE is -o FILE. */
    assert_int_equal(
        run("init n=64 phi=0.9 potential=harmonic seed=2 --quiet out=kw.xyz"),
        0);
    assert_true(same_bytes("kv.xyz", "kw.xyz"));
    assert_int_equal(run("modulus kv.xyz dgamma=0"), 2);
    assert_non_null(strstr(err_text, "--dgamma: 0 must be in (0, 0.1]"));
    assert_int_equal(run("eval kv.xyz offset=0.5"), 0);
    assert_int_equal(run("corr nowhere dr=0"), 2);
    assert_non_null(strstr(err_text, "--dr: 0 must be > 0"));
    assert_int_equal(run("mips nowhere area_error=2"), 2);
    assert_non_null(strstr(err_text, "--area-error: 2 is outside (0, 1)"));
    /* softdisk help COMMAND: the usage, and for a command that reads a
     * parameter file the keys it reads, from the parameter table. */
    assert_int_equal(run("help run"), 0);
    assert_non_null(strstr(out_text, "usage: softdisk run"));
    assert_non_null(strstr(out_text, "\n  vpar "));
    assert_non_null(strstr(out_text, "[r0/t0] default 0, [0, 10]; srf-cpv; "
                                     "run, flowcurve or ensemble"));
    assert_null(strstr(out_text, "\n  rates "));
    assert_int_equal(run("help flowcurve"), 0);
    assert_non_null(strstr(out_text, "\n  rates "));
    assert_null(strstr(out_text, "\n  bracket "));
    assert_int_equal(run("help fc-sweep"), 0);
    assert_non_null(strstr(out_text, "\n  bracket "));
    assert_int_equal(run("help init"), 0);
    assert_non_null(strstr(out_text, "usage: softdisk init"));
    assert_null(strstr(out_text, "keys ("));
    assert_int_equal(run("help nope"), 2);
    assert_non_null(strstr(err_text, "unknown command 'nope'"));
    assert_int_equal(run("fc-sweep --help"), 0);
    assert_non_null(strstr(out_text, "usage: softdisk fc-sweep"));
    assert_int_equal(run("fc-sweep s.ini"), 2);
    assert_non_null(
        strstr(err_text, "needs a scene at constant force: scene = srf-csf"));
    /* Nothing stagnates: an upper bound, not f_c 0; an ignored key. */
    write_file("w.ini", "scene = srf-csf\nn = 16\nphi = 0.925\ntime = 20\n"
                        "f_start = 0.05\nstop_speed = 1e-5\nout = w\n");
    assert_int_equal(run("fc-sweep w.ini"), 0);
    assert_non_null(strstr(out_text, "f_c N=16 seed=1 < 0.05 eps/r0"));
    assert_non_null(strstr(out_text, "20 t0: < 0.05; 80 t0: < 0.05; 320 t0"));
    assert_int_equal(run("fc-sweep w.ini transient=5 --force"), 2);
    assert_non_null(strstr(err_text, "command line: transient is a key of "
                                     "softdisk run, softdisk flowcurve or "
                                     "softdisk ensemble"));
    /* mips on SRF runs: a table and f*; on an SS run: refused. */
    write_file("a.ini", "scene = srf-csf\nn = 128\nphi = 0.925\ntime = 300\n"
                        "transient = 50\nsample_every = 5\n");
    assert_int_equal(run("run a.ini f=0.002 out=ma --quiet"), 0);
    assert_int_equal(run("run a.ini f=0.03 out=mb --quiet"), 0);
    assert_int_equal(run("mips ma mb"), 0);
    assert_non_null(strstr(out_text, "# run f[eps/r0] f_over_p0"));
    assert_non_null(strstr(out_text, "\nma 0.002 "));
    assert_non_null(strstr(out_text, "\nspeed_threshold "));
    assert_non_null(strstr(out_text, "\nf_star "));
    assert_int_equal(run("mips o"), 1);
    assert_non_null(strstr(err_text, "is not an SRF scene"));
    assert_int_equal(run("mips ma --area-error 2"), 2);
    assert_int_equal(run("params --markdown"), 0);
    assert_non_null(strstr(out_text, "| `gdot` |"));
}

/* A state file keeps its potential: a run from a Hertzian packing without
 * a potential key runs Hertzian (its first row has the packing's contact
 * pressure), a different potential is refused naming both, and eval
 * refuses a --potential that contradicts the header. */
/* The avalanches of RUN/avalanches.csv (in dir_path), each asserted to be
 * resolved to at most h (its last column). */
static size_t avalanches_resolved_to(const char *run_dir, double h)
{
    char path[600], buf[1024];
    size_t n = 0;
    FILE *fp;
    snprintf(path, sizeof path, "%s/%s/avalanches.csv", dir_path, run_dir);
    fp = fopen(path, "r");
    assert_non_null(fp);
    while (fgets(buf, sizeof buf, fp) != NULL) {
        const char *c = strrchr(buf, ',');
        if (buf[0] == '#' || strncmp(buf, "first_step", 10) == 0)
            continue;
        assert_non_null(c);
        assert_true(strtod(c + 1, NULL) <= h * (1.0 + 1e-9));
        n++;
    }
    fclose(fp);
    return n;
}

/* The quasi-static scenes through softdisk run: the files and columns of
 * a run, the AQRD constraint in every row, the keys of the dynamics
 * refused by name, and the commands that do not apply refusing them. */
static void test_cli_quasistatic_runs_and_refusals(void **state)
{
    char path[600], buf[1024];
    FILE *fp;
    size_t n = 0;
    (void)state;
    write_file("q.ini", "scene = aqs\nn = 64\nphi = 0.9\ndgamma = 2e-4\n"
                        "steps = 40\ntransient = 10\nout = q\n");
    assert_int_equal(run("run q.ini --quiet"), 0);
    assert_non_null(strstr(out_text, "sigma[eps/r0^2] "));
    assert_non_null(strstr(out_text, "(quasi-static: no checkpoint)"));
    assert_null(strstr(out_text, "stability_margin"));
    snprintf(path, sizeof path, "%s/q/series.csv", dir_path);
    fp = fopen(path, "r");
    assert_non_null(fp);
    assert_non_null(fgets(buf, sizeof buf, fp));
    assert_string_equal(buf, "step,strain,sigma[eps/r0^2],pressure[eps/r0^2],"
                             "energy_per_disk[eps],z,max_force[eps/r0],moved,"
                             "max_move[r0],fire_iterations\n");
    while (fgets(buf, sizeof buf, fp) != NULL)
        n++;
    fclose(fp);
    assert_int_equal(n, 41); /* the initial minimum and 40 steps */
    assert_int_equal(run("run q.ini --quiet"), 2);
    assert_non_null(strstr(err_text, "exists: use --force"));
    assert_int_equal(run("run --resume q --quiet"), 1);
    assert_non_null(strstr(err_text, "quasi-static and writes no checkpoint"));
    /* Keys of the dynamics name the scenes that have them. */
    assert_int_equal(run("run q.ini dt=0.05 --force --quiet"), 2);
    assert_non_null(strstr(err_text, "dt is a key of scene ss, srf-csf or "
                                     "srf-cpv; scene aqs does not use it"));
    assert_int_equal(run("run q.ini deps=1e-3 --force --quiet"), 2);
    assert_non_null(strstr(err_text, "deps is a key of scene aqrd"));
    assert_int_equal(run("run q.ini dgamma=0 --force --quiet"), 2);
    assert_non_null(strstr(err_text, "dgamma = 0 is outside"));
    assert_int_equal(run("flowcurve q.ini rates=1e-4 --quiet"), 2);
    assert_non_null(strstr(err_text, "scene aqs is a quasi-static protocol"));
    /* AQRD: f and the constraint in every row. */
    write_file("r.ini", "scene = aqrd\nn = 64\nphi = 0.9\ndeps = 2e-3\n"
                        "travel = 0.06\nout = r\n");
    assert_int_equal(run("run r.ini --quiet"), 0);
    assert_non_null(strstr(out_text, "f[eps/r0] "));
    assert_non_null(strstr(out_text, "sigma_R[eps/r0^2] "));
    snprintf(path, sizeof path, "%s/r/series.csv", dir_path);
    fp = fopen(path, "r");
    assert_non_null(fp);
    assert_non_null(fgets(buf, sizeof buf, fp));
    assert_non_null(strstr(buf, ",constraint[r0]\n"));
    n = 0;
    while (fgets(buf, sizeof buf, fp) != NULL) {
        const char *c = strrchr(buf, ',');
        assert_non_null(c);
        /* Σ n·Δr is rounding, accumulated over the FIRE iterations of a
         * step (1e-13 r0 measured; its terms reach 1e-2 r0). The library
         * test bounds it relative to its terms. */
        assert_true(fabs(strtod(c + 1, NULL)) < 1e-11);
        n++;
    }
    fclose(fp);
    assert_int_equal(n, 31);
    /* Refinement: every avalanche resolved to dgamma / 2^4, and the
     * displacement fields of the dropping substeps, each summing to zero
     * (Σ F_i = 0 exactly in every FIRE step, so Σ Δr_i is rounding). */
    write_file("qr.ini", "scene = aqs\nn = 64\nphi = 0.9\ndgamma = 1e-3\n"
                         "steps = 100\nrefine = 4\nfields = 1\nout = qr\n");
    assert_int_equal(run("run qr.ini --quiet"), 0);
    n = avalanches_resolved_to("qr", 1e-3 / 16.0);
    assert_true(n >= 1);
    {
        char cmd[1200];
        snprintf(cmd, sizeof cmd,
                 "cd %s/qr/fields && for f in sub-*.txt; do awk '!/^#/ "
                 "{ sx += $4; sy += $5; n++ } END { if (n != 64 || sx > "
                 "1e-12 || sx < -1e-12 || sy > 1e-12 || sy < -1e-12) "
                 "exit 1 }' $f || exit 1; done; ls | grep -c sub- > ../count",
                 dir_path);
        assert_int_equal(system(cmd), 0);
        snprintf(path, sizeof path, "%s/qr/count", dir_path);
        fp = fopen(path, "r");
        assert_non_null(fp);
        assert_non_null(fgets(buf, sizeof buf, fp));
        fclose(fp);
        assert_true(atoi(buf) >= (int)n);
    }
    /* AQRD refined: each avalanche located to deps / 8, and the travel of
     * the last row is exactly steps deps. */
    write_file("rr.ini", "scene = aqrd\nn = 64\nphi = 0.9\ndeps = 4e-3\n"
                         "steps = 60\nrefine = 3\nout = rr\n");
    assert_int_equal(run("run rr.ini --quiet"), 0);
    assert_true(avalanches_resolved_to("rr", 4e-3 / 8.0) >= 1);
    snprintf(path, sizeof path, "%s/rr/series.csv", dir_path);
    fp = fopen(path, "r");
    assert_non_null(fp);
    while (fgets(buf, sizeof buf, fp) != NULL)
        if (strncmp(buf, "60,", 3) == 0)
            assert_true(strtod(buf + 3, NULL) == 60 * 4e-3);
    fclose(fp);
}

/* softdisk compare: a run folder against itself agrees (exit 0); two
 * summaries 10 standard errors apart disagree (exit 1); bad arguments and
 * results it cannot compare exit 2, never 1. */
static void test_cli_compare_verdicts_and_exit_status(void **state)
{
    (void)state;
    write_file("s.ini", "scene = ss\nn = 64\nsteps = 200\nout = o\n");
    assert_int_equal(run("run s.ini --quiet"), 0);
    assert_int_equal(run("compare o o"), 0);
    assert_non_null(strstr(out_text, "\nverdict agree ("));
    assert_non_null(strstr(out_text, "sigma[eps/r0^2] "));
    write_file("a-summary.txt",
               "sigma[eps/r0^2] 0.001 1e-05 400 2 8 1 0.5 0\nN 64 disks\n");
    write_file("b-summary.txt", "sigma[eps/r0^2] 0.0011414213562373096 1e-05 "
                                "400 2 8 1 0.5 0\nN 64 disks\n");
    assert_int_equal(run("compare a-summary.txt b-summary.txt"), 1);
    assert_non_null(strstr(out_text, " z 10 DISAGREE"));
    assert_non_null(strstr(out_text, "\nverdict disagree (1 of 2)\n"));
    assert_int_equal(run("compare o"), 2);
    assert_non_null(strstr(err_text, "needs two results"));
    assert_int_equal(run("compare o o --z -1"), 2);
    assert_non_null(strstr(err_text, "--z -1: not a finite positive number"));
    assert_int_equal(run("compare o o/final.xyz"), 2);
    assert_non_null(strstr(err_text, "different kinds of result"));
    assert_int_equal(run("compare o no-such-summary.txt"), 2);
}

/* export-lammps and import-lammps: the files, the potential taken from a
 * state file, the refusals as usage errors (exit 2), and a dump read back
 * through the command line (the LAMMPS run itself: make crossval-lammps). */
static void test_cli_lammps_bridge(void **state)
{
    (void)state;
    assert_int_equal(run("init --n 16 --phi 0.9 --potential hertzian --seed 2 "
                         "--quiet -o h.xyz"),
                     0);
    assert_int_equal(
        run("export-lammps h.xyz scene=ss integrator=euler steps=3 out=x"), 0);
    assert_non_null(strstr(out_text, "x/{initial.xyz,data.lmp,in.lmp,"
                                     "softdisk.ini}"));
    assert_int_equal(run("eval x/initial.xyz"), 0);
    /* softdisk.ini is the scene (run in its folder: init = initial.xyz). */
    assert_int_equal(run("run x/softdisk.ini init=x/initial.xyz out=x/sd "
                         "--quiet"),
                     0);
    {
        char path[600], *summary;
        snprintf(path, sizeof path, "%s/x/sd/summary.txt", dir_path);
        summary = sd_test_slurp(path, NULL);
        assert_non_null(summary);
        assert_non_null(strstr(summary, "\nsteps 3\n"));
        free(summary);
    }
    assert_int_equal(run("export-lammps h.xyz scene=ss steps=3 out=y"), 2);
    assert_non_null(strstr(err_text, "integrator = heun (default)"));
    assert_int_equal(run("export-lammps h.xyz scene=ss potential=harmonic "
                         "integrator=euler steps=3 out=y"),
                     2);
    assert_non_null(strstr(err_text, "potential=hertzian"));
    write_file("a.dump", "ITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS pp pp "
                         "pp\n0 10\n0 10\n-0.5 0.5\nITEM: ATOMS id radius "
                         "x y\n1 1 3 4\n");
    assert_int_equal(run("import-lammps a.dump -o a.xyz"), 2);
    assert_non_null(strstr(err_text, "--potential"));
    assert_int_equal(run("import-lammps a.dump --potential hertzian -o a.xyz"),
                     0);
    assert_int_equal(run("eval a.xyz"), 0);
    assert_non_null(strstr(out_text, "contacts 0"));
    assert_int_equal(run("import-lammps x"), 1);
    assert_non_null(strstr(err_text, "final.dump"));
}

/* mkdir of a folder in the test's folder. */
static int mkdir_in(const char *name)
{
    char path[600];
    snprintf(path, sizeof path, "%s/%s", dir_path, name);
    return mkdir(path, 0777);
}

/* softdisk verify: an exact forces case and a dynamics case pass; the
 * same forces case against an oracle file with one force changed by
 * 1e-12 of the largest fails (exit 1) naming the row; a packings case
 * --write writes its means, and verify then compares them on other
 * seeds. */
static void test_cli_verify_reference_cases(void **state)
{
    char cwd[400], text[4096], *oracle, *at;
    (void)state;
    assert_non_null(getcwd(cwd, sizeof cwd));
    snprintf(text, sizeof text,
             "# test cases\nforces fp %s/golden/force/harmonic_periodic.xyz "
             "%s/golden/force/harmonic_periodic.txt\ndynamics dy "
             "%s/golden/dynamics/csf_hertzian_euler.ini "
             "%s/golden/dynamics/csf_hertzian_euler.txt\n",
             cwd, cwd, cwd, cwd);
    assert_int_equal(mkdir_in("ref"), 0);
    write_file("ref/cases.txt", text);
    assert_int_equal(run("verify ref"), 0);
    assert_non_null(strstr(out_text, "verify: 2 of 2 cases pass"));
    assert_non_null(strstr(out_text, "| dy | step 20: positions, / L |"));
    /* One force off by 1e-12 of the largest component. */
    snprintf(text, sizeof text, "%s/golden/force/harmonic_periodic.txt", cwd);
    oracle = sd_test_slurp(text, NULL);
    assert_non_null(oracle);
    at = strstr(oracle, "\nforce 0 ");
    assert_non_null(at);
    {
        double fx = strtod(at + 9, NULL), big = 0.0;
        char *line = oracle, *copy;
        size_t len = strlen(oracle);
        while ((line = strstr(line, "\nforce ")) != NULL) {
            double a, b;
            unsigned long i;
            if (sscanf(line + 7, "%lu %lf %lf", &i, &a, &b) == 3)
                big = fmax(big, fmax(fabs(a), fabs(b)));
            line++;
        }
        copy = malloc(len + 64);
        assert_non_null(copy);
        snprintf(copy, len + 64, "%.*s\nforce 0 %.20e%s", (int)(at - oracle),
                 oracle, fx + 1e-12 * big, strchr(at + 9, ' '));
        write_file("ref/bad.txt", copy);
        free(copy);
    }
    free(oracle);
    snprintf(text, sizeof text,
             "forces bad %s/golden/force/harmonic_periodic.xyz bad.txt\n", cwd);
    write_file("ref/cases.txt", text);
    assert_int_equal(run("verify ref"), 1);
    at = strstr(out_text, "| bad | forces, / max |F component| | ");
    assert_non_null(at);
    /* measured about 1e-12 (the change) against 1e-14 */
    assert_true(fabs(strtod(at + 38, NULL) - 1e-12) < 2e-14);
    assert_true(strstr(at, "| FAIL |") < strchr(at, '\n'));
    assert_non_null(strstr(at, "| FAIL |"));
    assert_non_null(strstr(out_text, "verify: 0 of 1 cases pass"));
    /* A packings case: --write, then verify on other seeds. */
    write_file("ref/p.ini", "n = 16\npotential = harmonic\nphis = 0.88,0.9\n"
                            "seeds = 1:4\nz_max = 4.5\n");
    write_file("ref/cases.txt", "packings fire p.ini p.txt\n");
    assert_int_equal(run("verify ref --write"), 0);
    snprintf(text, sizeof text, "%s/ref/p.txt", dir_path);
    oracle = sd_test_slurp(text, NULL);
    assert_non_null(oracle);
    assert_non_null(strstr(oracle, "\n0.88 p0 "));
    assert_non_null(strstr(oracle, "\n0.9 z "));
    free(oracle);
    run("verify ref");
    assert_non_null(strstr(out_text, "| fire | phi 0.88: p0 "));
    assert_non_null(strstr(out_text, "| fire | phi 0.9: z "));
    assert_int_equal(run("verify nowhere"), 1);
    assert_int_equal(run("verify"), 2);
}

static void test_cli_state_file_potential_is_respected(void **state)
{
    double p_h, p_harm, pxx, pyy;
    char *series, *row, path[600];
    (void)state;
    assert_int_equal(run("init --n 64 --phi 0.9137 --potential hertzian "
                         "--seed 5 --quiet -o h.xyz"),
                     0);
    assert_int_equal(run("eval h.xyz"), 0);
    p_h = value_of(out_text, "pressure");
    assert_int_equal(run("eval h.xyz --as-potential harmonic"), 0);
    p_harm = value_of(out_text, "pressure");
    /* The two potentials differ on this packing by far more than any
     * rounding: the check below can tell which ran. */
    assert_true(fabs(p_h - p_harm) > 0.1 * p_h);
    assert_int_equal(run("eval h.xyz --potential harmonic"), 2);
    assert_non_null(strstr(err_text, "h.xyz:2 says potential=hertzian, "
                                     "--potential says harmonic"));
    assert_int_equal(run("eval h.xyz --potential=hertzian"), 0);
    sd_assert_close(value_of(out_text, "pressure"), p_h, 0, 0);
    write_file("h.ini", "scene = ss\ninit = h.xyz\ngdot = 3.7e-4\n"
                        "steps = 20\nsample_every = 10\nout = hr\n");
    assert_int_equal(run("run h.ini --quiet"), 0);
    snprintf(path, sizeof path, "%s/hr/series.csv", dir_path);
    series = sd_test_slurp(path, NULL);
    assert_non_null(series);
    row = strchr(series, '\n') + 1;
    /* step,t,strain,sigma,pressure,pxx_c,pyy_c,... of step 0 */
    assert_int_equal(
        sscanf(row, "%*[^,],%*[^,],%*[^,],%*[^,],%*[^,],%lf,%lf", &pxx, &pyy),
        2);
    sd_assert_close(0.5 * (pxx + pyy), p_h, 1e-15, 0);
    free(series);
    {
        char *ini;
        snprintf(path, sizeof path, "%s/hr/params.ini", dir_path);
        ini = sd_test_slurp(path, NULL);
        assert_non_null(ini);
        assert_non_null(strstr(ini, "\npotential = hertzian "));
        free(ini);
    }
    assert_int_equal(run("run h.ini potential=harmonic out=hx --quiet"), 2);
    assert_non_null(strstr(err_text, "init = h.xyz: its header says "
                                     "potential=hertzian, but the scene's "
                                     "potential is harmonic (command "
                                     "line)"));
    write_file("hh.ini", "scene = ss\ninit = h.xyz\npotential = harmonic\n"
                         "steps = 20\nout = hy\n");
    assert_int_equal(run("run hh.ini --quiet"), 2);
    assert_non_null(strstr(err_text, "(hh.ini:3)"));
    /* Nothing was made for the refused runs. */
    assert_false(exists("hx"));
    assert_false(exists("hy"));
    assert_int_equal(run("run --resume hx --quiet"), 1);
    /* A checkpoint is not a state file, and says what to do. */
    assert_int_equal(run("run h.ini init=hr/checkpoint.bin out=hz --quiet"), 1);
    assert_non_null(strstr(err_text, "is a softdisk checkpoint, not a state "
                                     "file: continue its run with softdisk "
                                     "run --resume"));
}

/* Every line "NAME VALUE ..." of a command's output whose second word is a
 * number has more after it: its unit or a note in parentheses. */
static void assert_every_value_has_a_unit(const char *text)
{
    const char *line = text;
    size_t values = 0;
    while (line != NULL && *line != '\0') {
        const char *end = strchr(line, '\n');
        const size_t n = end ? (size_t)(end - line) : strlen(line);
        char buf[512], name[128], value[128], rest[128];
        double v;
        char *stop;
        snprintf(buf, sizeof buf, "%.*s", (int)n, line);
        if (sscanf(buf, "%127s %127s", name, value) == 2) {
            v = strtod(value, &stop);
            if (*stop == '\0' && stop != value && isfinite(v)) {
                if (sscanf(buf, "%*s %*s %127s", rest) != 1)
                    fail_msg("a value without a unit: '%s'", buf);
                values++;
            }
        }
        line = end ? end + 1 : NULL;
    }
    assert_true(values >= 10);
}

/* softdisk plot: usage, a folder without series.csv named, and a run
 * that does not fail without gnuplot. softdisk modulus: a unit on every
 * value line, and a nonlinear G0 (no smaller step allowed) said on the
 * G0 and V_s lines. */
static void test_cli_plot_and_modulus_caveats(void **state)
{
    char path[600];
    FILE *fp;
    (void)state;
    assert_int_equal(run("plot"), 2);
    assert_non_null(strstr(err_text, "missing RUNDIR"));
    assert_int_equal(run("plot a b"), 2);
    assert_non_null(strstr(err_text, "one RUNDIR only"));
    assert_int_equal(run("plot --help"), 0);
    assert_non_null(strstr(out_text, "usage: softdisk plot RUNDIR"));
    assert_int_equal(run("--help"), 0);
    assert_non_null(strstr(out_text, "\n  plot "));
    assert_int_equal(run("plot ."), 1);
    assert_non_null(strstr(err_text, "cannot open ./series.csv"));
    write_file("s.ini", "scene = srf-csf\nf = 0.01\nn = 64\nsteps = 50\n"
                        "transient = 10\nout = o\n");
    assert_int_equal(run("run s.ini --quiet"), 0);
    snprintf(path, sizeof path, "%s/o/series.png", dir_path);
    fp = fopen(path, "r");
    if (fp != NULL)
        fclose(fp);
    else
        assert_non_null(strstr(err_text, "gnuplot-nox, then run gnuplot "
                                         "o/series.gp"));
    assert_int_equal(run("plot o"), fp != NULL ? 0 : 1);
    assert_int_equal(run("init --n 128 --phi 0.9137 --potential hertzian "
                         "--seed 5 --quiet -o p.xyz"),
                     0);
    assert_int_equal(run("modulus p.xyz"), 0);
    assert_every_value_has_a_unit(out_text);
    assert_non_null(strstr(out_text, " eps/r0^2\nG0_half "));
    assert_non_null(strstr(out_text, " r0^-2\nV_s "));
    assert_non_null(strstr(out_text, " r0/t0\nlinearity "));
    assert_non_null(strstr(out_text, "\nretries 0 "));
    assert_non_null(strstr(out_text, "\ntry 1 dgamma 1e-05 G0 "));
    assert_int_equal(run("modulus p.xyz --dgamma 0.05 --dgamma-min 0.05"), 0);
    assert_every_value_has_a_unit(out_text);
    assert_non_null(strstr(out_text, "\nlinear no "));
    assert_non_null(strstr(out_text, " eps/r0^2 (nonlinear at every step "
                                     "tried: not the linear response)\n"));
    assert_non_null(strstr(out_text, " r0/t0 (from a nonlinear G0: not the "
                                     "linear response)\n"));
    assert_int_equal(run("modulus p.xyz --dgamma-min 0"), 2);
    assert_non_null(strstr(err_text, "--dgamma-min: 0 must be in (0, 0.1]"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(
            test_cli_usage_errors_exit_2_with_one_line, setup, teardown),
        cmocka_unit_test_setup_teardown(
            test_cli_bad_files_exit_1_naming_file_and_line, setup, teardown),
        cmocka_unit_test_setup_teardown(test_cli_init_then_eval_round_trip,
                                        setup, teardown),
        cmocka_unit_test_setup_teardown(test_cli_run_errors_and_folder_rules,
                                        setup, teardown),
        cmocka_unit_test_setup_teardown(test_cli_quasistatic_runs_and_refusals,
                                        setup, teardown),
        cmocka_unit_test_setup_teardown(
            test_cli_compare_verdicts_and_exit_status, setup, teardown),
        cmocka_unit_test_setup_teardown(test_cli_lammps_bridge, setup,
                                        teardown),
        cmocka_unit_test_setup_teardown(test_cli_verify_reference_cases, setup,
                                        teardown),
        cmocka_unit_test_setup_teardown(
            test_cli_state_file_potential_is_respected, setup, teardown),
        cmocka_unit_test_setup_teardown(test_cli_plot_and_modulus_caveats,
                                        setup, teardown),
    };
    return cmocka_run_group_tests_name("cli", tests, NULL, NULL);
}
