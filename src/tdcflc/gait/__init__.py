"""tdcflc.gait"""
