import sys

from tools.anim_blender.app import main

sys.exit(main())
