/* softdisk export-lammps and import-lammps: the LAMMPS bridge
 * (include/softdisk/lammps.h, docs/crossval.md). */
#include "app.h"

#include "softdisk/lammps.h"
#include "softdisk/run.h"

#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

const char *const app_usage_export_lammps =
    "usage: softdisk export-lammps SCENE.ini|STATE.xyz [key=value ...] "
    "out=DIR\n"
    "\n"
    "Writes the scene (ss, srf-csf or srf-cpv, Euler) as a stock LAMMPS run\n"
    "into DIR: initial.xyz (the state softdisk run would start from),\n"
    "data.lmp, in.lmp, and softdisk.ini (the same scene for softdisk).\n"
    "A STATE.xyz is run with the keys' defaults and key=value (give at\n"
    "least scene=ss|srf-csf|srf-cpv, its drive, integrator=euler and a run\n"
    "length, e.g. steps=K). Then, in DIR:\n"
    "  lmp -in in.lmp              (writes series.txt and final.dump)\n"
    "  softdisk run softdisk.ini   (writes softdisk/)\n"
    "  softdisk import-lammps DIR  (writes lammps/final.xyz, forces.csv,\n"
    "                               series.csv)\n"
    "and softdisk compare DIR/lammps/... DIR/softdisk/... side by side.\n"
    "Refused: integrator = heun, reversals, stagnation stops, snapshots,\n"
    "radii other than 1 and 1.4 (LAMMPS cannot run them as softdisk does).\n";

const char *const app_usage_import_lammps =
    "usage: softdisk import-lammps DIR\n"
    "       softdisk import-lammps FILE.dump --potential harmonic|hertzian\n"
    "                              -o OUT.xyz [--forces OUT.csv]\n"
    "\n"
    "DIR: a folder of softdisk export-lammps after LAMMPS ran in it; writes\n"
    "DIR/lammps/final.xyz, forces.csv (contact forces, eps/r0, as eval\n"
    "--forces) and series.csv (softdisk's column names and units).\n"
    "FILE.dump: one snapshot of a LAMMPS custom dump with columns id radius\n"
    "x y (fx fy for --forces; d_nx d_ny become directions) as extended XYZ;\n"
    "a dump does not say the potential, so --potential is required. The\n"
    "strain written is the tilt over L (a dump holds no more).\n";

int app_cmd_export_lammps(int argc, char **argv)
{
    struct sd_params p;
    struct sd_error err;
    const char *file = NULL;
    int k, rc = EXIT_SUCCESS;
    sd_error_clear(&err);
    for (k = 1; k < argc; k++)
        if (strcmp(argv[k], "--help") == 0 || strcmp(argv[k], "-h") == 0) {
            fputs(app_usage_export_lammps, stdout);
            return EXIT_SUCCESS;
        }
    if (sd_params_init(&p, &err) != SD_OK) {
        fprintf(stderr, "softdisk export-lammps: %s\n", err.msg);
        return EXIT_FAILURE;
    }
    for (k = 1; k < argc && rc == EXIT_SUCCESS; k++) {
        const char *a = argv[k];
        size_t n = strlen(a);
        if (a[0] == '-') {
            fprintf(stderr, "softdisk export-lammps: unknown option '%s'\n%s",
                    a, app_usage_export_lammps);
            rc = EXIT_USAGE;
        } else if (strchr(a, '=') != NULL) {
            if (file == NULL) {
                fprintf(stderr, "softdisk export-lammps: the scene or state "
                                "file comes before key=value words\n");
                rc = EXIT_USAGE;
            } else if (sd_params_set_arg(&p, a, &err) != SD_OK) {
                fprintf(stderr, "softdisk export-lammps: %s\n", err.msg);
                rc = EXIT_USAGE;
            }
        } else if (file != NULL) {
            fprintf(stderr,
                    "softdisk export-lammps: one scene or state file "
                    "only ('%s' and '%s')\n",
                    file, a);
            rc = EXIT_USAGE;
        } else {
            file = a;
            if (n > 4 && strcmp(a + n - 4, ".xyz") == 0) {
                char word[SD_PATH_MAX + 8];
                snprintf(word, sizeof word, "init=%s", a);
                if (sd_params_set_arg(&p, word, &err) != SD_OK) {
                    fprintf(stderr, "softdisk export-lammps: %s\n", err.msg);
                    rc = EXIT_USAGE;
                }
            } else if (sd_params_read_file(&p, a, &err) != SD_OK) {
                fprintf(stderr, "softdisk export-lammps: %s\n", err.msg);
                rc = err.code == SD_EIO ? EXIT_FAILURE : EXIT_USAGE;
            }
        }
    }
    if (rc == EXIT_SUCCESS && file == NULL) {
        fprintf(stderr,
                "softdisk export-lammps: missing SCENE.ini or "
                "STATE.xyz\n%s",
                app_usage_export_lammps);
        rc = EXIT_USAGE;
    }
    if (rc == EXIT_SUCCESS &&
        (sd_run_resolve_init(&p, file, &err) != SD_OK ||
         sd_params_validate(&p, SD_PARAMS_RUN, file, &err) != SD_OK)) {
        fprintf(stderr, "softdisk export-lammps: %s\n", err.msg);
        rc = err.code == SD_EIO ? EXIT_FAILURE : EXIT_USAGE;
    }
    if (rc == EXIT_SUCCESS) {
        if (sd_lammps_export(&p, p.out, stderr, &err) != SD_OK) {
            fprintf(stderr, "softdisk export-lammps: %s\n", err.msg);
            rc = err.code == SD_EINVAL ? EXIT_USAGE : EXIT_FAILURE;
        } else
            printf("softdisk export-lammps: %s/{initial.xyz,data.lmp,in.lmp,"
                   "softdisk.ini}\n",
                   p.out);
    }
    sd_params_free(&p);
    return rc;
}

int app_cmd_import_lammps(int argc, char **argv)
{
    const char *in = NULL, *pot_name = NULL, *out = NULL, *forces = NULL;
    struct sd_error err;
    struct stat sb;
    int k;
    sd_error_clear(&err);
    for (k = 1; k < argc; k++) {
        const char *a = argv[k];
        const char **dst = NULL;
        if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
            fputs(app_usage_import_lammps, stdout);
            return EXIT_SUCCESS;
        }
        if (strcmp(a, "--potential") == 0)
            dst = &pot_name;
        else if (strcmp(a, "-o") == 0)
            dst = &out;
        else if (strcmp(a, "--forces") == 0)
            dst = &forces;
        if (dst != NULL) {
            if (k + 1 >= argc) {
                fprintf(stderr, "softdisk import-lammps: %s needs a value\n",
                        a);
                return EXIT_USAGE;
            }
            *dst = argv[++k];
        } else if (a[0] == '-' || in != NULL) {
            fprintf(stderr, "softdisk import-lammps: unexpected '%s'\n%s", a,
                    app_usage_import_lammps);
            return EXIT_USAGE;
        } else
            in = a;
    }
    if (in == NULL) {
        fprintf(stderr, "softdisk import-lammps: missing DIR or FILE.dump\n%s",
                app_usage_import_lammps);
        return EXIT_USAGE;
    }
    if (stat(in, &sb) == 0 && S_ISDIR(sb.st_mode)) {
        if (pot_name != NULL || out != NULL || forces != NULL) {
            fprintf(stderr, "softdisk import-lammps: a folder takes no "
                            "--potential, -o or --forces (its initial.xyz "
                            "says the potential)\n");
            return EXIT_USAGE;
        }
        if (sd_lammps_import_dir(in, &err) != SD_OK) {
            fprintf(stderr, "softdisk import-lammps: %s\n", err.msg);
            return EXIT_FAILURE;
        }
        printf("softdisk import-lammps: %s/lammps/{final.xyz,forces.csv,"
               "series.csv}\n",
               in);
        return EXIT_SUCCESS;
    }
    {
        enum sd_potential pot;
        if (pot_name == NULL || out == NULL) {
            fprintf(stderr, "softdisk import-lammps: a dump needs --potential "
                            "harmonic|hertzian (a dump does not say it) and "
                            "-o OUT.xyz\n");
            return EXIT_USAGE;
        }
        if (sd_potential_parse(pot_name, &pot, &err) != SD_OK) {
            fprintf(stderr, "softdisk import-lammps: --potential: %s\n",
                    err.msg);
            return EXIT_USAGE;
        }
        if (sd_lammps_dump_to_xyz(in, pot, out, forces, &err) != SD_OK) {
            fprintf(stderr, "softdisk import-lammps: %s\n", err.msg);
            return EXIT_FAILURE;
        }
    }
    return EXIT_SUCCESS;
}
