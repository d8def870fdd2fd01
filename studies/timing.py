"""Run the `timing` study (same code as `exo-opt study timing`): python studies/timing.py [OUT_DIR]."""

from exo_opt.studies import main

if __name__ == "__main__":
    main("timing")
