"""Run the `glowinski9` study (same code as `exo-opt study glowinski9`): python studies/glowinski9.py [OUT_DIR]."""

from exo_opt.studies import main

if __name__ == "__main__":
    main("glowinski9")
