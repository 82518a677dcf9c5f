import sys

from tools.particle_editor.app import main

sys.exit(main())
