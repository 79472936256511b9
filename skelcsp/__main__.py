from skelcsp.cli import run

run()
