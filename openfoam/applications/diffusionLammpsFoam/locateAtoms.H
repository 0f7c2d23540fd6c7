// The local LAMMPS atoms handed to the ranks owning their cells
{
    costClock.timeIncrement();
    lammps.atoms(atomX, atomV, atomD, atomId);
    exchange.distribute(atomX, atomV, atomD, atomId, lammps.inGroup());
    locateTime = costClock.timeIncrement();
}
