"""python -m seeplan.cli"""

from seeplan.cli import main

main()
