from dynaclimb.cli import main

main()
