# seekmap_navgraph: navigation graph, doors and rooms from the robot's motion.
# Pure library: no files, no threads.
