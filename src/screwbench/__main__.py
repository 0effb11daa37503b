from screwbench.cli import console

console()
