"""Run the `ntu4` study (same code as `exo-opt study ntu4`): python studies/ntu4.py [OUT_DIR]."""

from exo_opt.studies import main

if __name__ == "__main__":
    main("ntu4")
