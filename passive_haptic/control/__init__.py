"""Control: the passive FME and passive constraint (`fme`) and the brake-control laws
(`controllers`)."""
