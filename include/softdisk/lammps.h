/**
 * @file lammps.h
 * The LAMMPS bridge (docs/crossval.md): a scene of softdisk as a LAMMPS
 * data file and input script that run it in stock LAMMPS, and LAMMPS's
 * output back in softdisk's formats, for softdisk compare.
 *
 * The scene in LAMMPS (Debian 12's 20220106 build: no fix brownian, no
 * pair harmonic/cut):
 * - pair granular with per-type-pair stiffness: `hooke` k = eps/d_ij^2
 *   gives the harmonic force (eps/d)(1 - r/d); `hertz` k = eps /
 *   (d_ij^(5/2) sqrt(R_ij)), R_ij = a_i a_j/(a_i + a_j), gives the
 *   Hertzian eps x sqrt(x)/d; no damping, no tangential force;
 * - the overdamped Euler step: every mass = dt, fix nve and fix viscous
 *   1.0, the velocities set to the forces before the run; velocity Verlet
 *   then moves x += dt (F + drive) to rounding;
 * - the drive through fix addforce with atom-style variables, evaluated
 *   on the positions before the step as softdisk does: simple shear
 *   gdot y_i in x (the affine flow; the box tilt follows through fix
 *   deform's variable style, whose variable is the change of the tilt
 *   since the run's start, remap none, one step ahead so the forces of
 *   step n are those of the tilt at step n); SRF-CSF f n_i; SRF-CPV
 *   f n_i with f = (vpar - (1/N) sum n.F)/((1/N) sum |n|^2) per step, the
 *   sum taken at post_force by a probe fix addforce of zero force whose
 *   energy variable is n_i.F_i;
 * - the directions n_i as per-atom properties d_nx, d_ny (fix
 *   property/atom, a Directions section of the data file).
 * Heun cannot be expressed (the exported scene is Euler; a Heun scene is
 * refused), and neither can reversals or stagnation stops.
 */
#ifndef SOFTDISK_LAMMPS_H
#define SOFTDISK_LAMMPS_H

#include "softdisk/error.h"
#include "softdisk/params.h"
#include "softdisk/potential.h"

#include <stdio.h>

/**
 * Write the scene of validated parameters @p p into folder @p dir
 * (created if missing): initial.xyz (the state the run starts from, as
 * softdisk run makes it), data.lmp, in.lmp (run in @p dir: `lmp -in
 * in.lmp`; it writes series.txt and final.dump) and softdisk.ini (the
 * same scene for softdisk, run in @p dir: init = initial.xyz, out =
 * softdisk). A line on @p log (or NULL) for a fresh packing.
 * @return SD_EINVAL naming what LAMMPS cannot run (scene, integrator,
 *         reversals, stagnation stops, snapshots, radii other than 1 and
 *         1.4); errors of making the state or writing the files
 */
enum sd_status sd_lammps_export(const struct sd_params *p, const char *dir,
                                FILE *log, struct sd_error *err);

/**
 * A LAMMPS custom dump of one snapshot (columns id radius x y, optional fx
 * fy and d_nx d_ny; any box, triclinic for Lees–Edwards) as a state file
 * @p xyz with potential @p pot, disks in id order, positions brought into
 * [0, L) (the tilt is the offset, the strain the tilt over L), and, when
 * @p forces is not NULL, its fx fy as a forces file (eval --forces).
 * @return SD_EFORMAT naming the file and line of what cannot be read
 */
enum sd_status sd_lammps_dump_to_xyz(const char *dump, enum sd_potential pot,
                                     const char *xyz, const char *forces,
                                     struct sd_error *err);

/**
 * Convert an exported folder after LAMMPS ran in it: final.dump becomes
 * lammps/final.xyz (the potential and the directions' presence from
 * initial.xyz; the strain is the tilt over L, a dump holds no more) and
 * lammps/forces.csv (the contact forces, the format of softdisk eval
 * --forces); series.txt becomes lammps/series.csv with softdisk's column
 * names. Each file is written atomically.
 * @return SD_EFORMAT naming the file and line of what cannot be read
 */
enum sd_status sd_lammps_import_dir(const char *dir, struct sd_error *err);

#endif
