# The table runners' model names and their scat-train overrides (sourced by table1.sh and
# table1_converged.sh): `settings NAME` prints the --set options of that row.
# shellcheck shell=bash
settings() {  # the scat-train overrides of a model
  case "$1" in
    baseline) echo "--set train.mode=baseline" ;;
    da) echo "--set train.mode=da" ;;
    ada) echo "--set train.mode=ada" ;;
    scat) echo "--set train.mode=scat" ;;
    cgs_only) echo "--set train.mode=scat --set scat.sdn=false" ;;
    sdn_only) echo "--set train.mode=scat --set scat.buffer=false --set scat.projection=false --set scat.ramp=false" ;;
    # White-noise augmentation with no generator and no second branch: half of the inputs get
    # Gaussian noise of σ drawn in [0, 0.44] (mean 0.22, the per-element RMS of ε = 135).
    # Is the adversarial branch more than noise augmentation (docs/results/noise_families.md)?
    noise) echo "--set train.mode=baseline --set augment.noise_prob=0.5 --set augment.noise_std_max=0.44" ;;
    # The paper's Tables 3 and 4 in shape: mode scat with one setting changed (ε at 640x192;
    # κ of the skip connections), one seed each unless the plan says more.
    scat_eps*) echo "--set train.mode=scat --set scat.epsilon=${1#scat_eps}" ;;
    scat_kappa*) echo "--set train.mode=scat --set scat.kappa=${1#scat_kappa}" ;;
    # The generator's Adam learning rate (default 1e-4): is a faster or slower adversary
    # harder than chance (issue "Evidence that SCAT hardens a model", section 3)?
    scat_glr*) echo "--set train.mode=scat --set scat.generator_lr=${1#scat_glr}" ;;
    *) echo "unknown model $1" >&2; exit 2 ;;
  esac
}
